// A trained policy's greedy decision on one observation, as evaluation takes
// it, with what the pictures show of it: the action probabilities and the
// node attention.
#pragma once

#include <vector>

#include "policy/model.h"
#include "sim/base/rng.h"
#include "sim/env/env.h"

namespace relnav::experiments {

struct Decision {
  int action = 0;
  std::vector<float> probs;         // per action
  std::vector<float> node_weights;  // per node of the observation's graph; empty when the policy has none
};

// With memory, *memory is the state before the step, and becomes the one
// after it when `advance`.
Decision model_decision(PolicyModel& model, const Observation& obs, torch::Tensor* memory, bool advance = true);

// An action drawn from `probs` (the sampled evaluation's choice, made from
// the recording's own seeded stream).
int sampled_action(const std::vector<float>& probs, Rng& rng);

}  // namespace relnav::experiments
