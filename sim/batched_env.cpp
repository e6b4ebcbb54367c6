#include "sim/batched_env.h"

#include <stdexcept>
#include <string>

namespace relnav {

BatchedEnv::BatchedEnv(int num_envs, const EnvFactory& make, uint64_t seed, int num_threads)
    : pool_(num_threads) {
  if (num_envs <= 0) throw std::invalid_argument("BatchedEnv: num_envs must be positive");
  for (int i = 0; i < num_envs; ++i) {
    envs_.push_back(make(i));
    if (!envs_.back()) throw std::invalid_argument("BatchedEnv: factory returned no env");
    rngs_.emplace_back(derive_seed(seed, static_cast<uint64_t>(i)));
  }
  results_.resize(static_cast<size_t>(num_envs));
}

void BatchedEnv::reset() {
  pool_.parallel_for(size(), [this](int b, int e) {
    for (int i = b; i < e; ++i) envs_[static_cast<size_t>(i)]->reset(rngs_[static_cast<size_t>(i)].next_u64());
  });
}

const std::vector<StepOutput>& BatchedEnv::step(const std::vector<int>& actions) {
  if (static_cast<int>(actions.size()) != size())
    throw std::invalid_argument("BatchedEnv::step: " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(size()) + " envs");
  pool_.parallel_for(size(), [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const size_t k = static_cast<size_t>(i);
      results_[k] = envs_[k]->step(actions[k]);
      if (results_[k].done) envs_[k]->reset(rngs_[k].next_u64());
    }
  });
  return results_;
}

}  // namespace relnav
