// Held-out evaluation of the scripted 3D policies (the random walk and the
// privileged oracle): the reference rows of a benchmark, and the check that
// every episode can be solved. Same episodes as `eval` of a checkpoint
// (eval_episode_seed, sim/env/evaluation.h), same SR / SPL / length definitions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/env/evaluation.h"
#include "sim/task/task_config.h"

namespace relnav::experiments {

struct ScriptedFailure {
  int64_t episode = 0;
  uint64_t seed = 0;
  Outcome outcome = Outcome::kNothing;
  int steps = 0;
};

struct ScriptedEvalResult {
  EvalResult eval;  // with its outcome counts
  // Scene redraws Env3D::reset needed (sum over episodes of attempts - 1).
  int64_t redraws = 0;
  int64_t unsolvable_redraws = 0;  // of those, for want of a witness (sim/task3d/env_3d.h)
  std::vector<ScriptedFailure> failures;  // in episode order
};

// `policy` is "random" (uniform actions from a per-episode RNG) or "oracle".
// The task must have navigation (3D); it is played as evaluation plays it
// (TaskConfig::for_evaluation). Deterministic for any
// `threads` (>= 1).
ScriptedEvalResult evaluate_scripted_3d(const TaskConfig& task, const std::string& policy, int64_t episodes,
                                        uint64_t seed, int threads);

}  // namespace relnav::experiments
