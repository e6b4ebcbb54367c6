// How a navigate-and-choose episode ended: a task rule, shared by every
// evaluation (checkpoints and the scripted policies) so that their outcome
// counts mean the same.
#pragma once

#include "sim/env/env.h"
#include "sim/task3d/env_3d.h"

namespace relnav {

enum class Outcome3D { kTarget, kTwin, kNothing, kStepLimit };
inline constexpr int kNumOutcomes3D = 4;
const char* outcome_name(Outcome3D o);  // "target", "twin", "nothing_in_reach", "step_limit"

// `last` is the step that ended `env`'s episode: the step limit, a choice of
// nothing within reach, of the target, or of another object of its category.
Outcome3D episode_outcome(const Env3D& env, const StepOutput& last);

}  // namespace relnav
