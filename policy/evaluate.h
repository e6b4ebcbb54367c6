// Held-out evaluation of a model: the episodes of eval_episode_seed, the
// tally of sim/env/evaluation.h, the task as evaluation plays it.
#pragma once

#include <cstdint>

#include "policy/model.h"
#include "policy/train_config.h"
#include "sim/env/evaluation.h"

namespace relnav {

// Greedy (argmax) actions unless `sample`; every episode runs to its end (a
// choice, or the step limit). Runs on the task settings of `cfg`.
EvalResult evaluate(PolicyModel& model, const TrainConfig& cfg, int64_t episodes, uint64_t seed,
                    bool sample = false);

}  // namespace relnav
