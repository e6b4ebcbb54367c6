#include "sim/task3d/outcome_3d.h"

namespace relnav {

const char* outcome_name(Outcome3D o) {
  switch (o) {
    case Outcome3D::kTarget: return "target";
    case Outcome3D::kTwin: return "twin";
    case Outcome3D::kNothing: return "nothing_in_reach";
    case Outcome3D::kStepLimit: return "step_limit";
  }
  return "?";
}

Outcome3D episode_outcome(const Env3D& env, const StepOutput& last) {
  if (last.truncated) return Outcome3D::kStepLimit;
  if (env.chosen_id() == 0) return Outcome3D::kNothing;
  return last.info.success ? Outcome3D::kTarget : Outcome3D::kTwin;
}

}  // namespace relnav
