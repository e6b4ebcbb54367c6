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
  episode_seeds_.resize(static_cast<size_t>(num_envs));
}

void BatchedEnv::start_episode(size_t i) {
  episode_seeds_[i] = rngs_[i].next_u64() >> 1;  // below kEvalSeedBase
  envs_[i]->reset(episode_seeds_[i]);
}

void BatchedEnv::reset() {
  pool_.parallel_for(size(), [this](int b, int e) {
    for (int i = b; i < e; ++i) start_episode(static_cast<size_t>(i));
  });
}

std::vector<const Observation*> BatchedEnv::observations() const {
  std::vector<const Observation*> out;
  out.reserve(envs_.size());
  for (const auto& e : envs_) out.push_back(&e->observation());
  return out;
}

BatchedEnvState BatchedEnv::state() const {
  BatchedEnvState st;
  for (const Rng& r : rngs_) st.rng.push_back(r.state());
  st.episode_seed = episode_seeds_;
  return st;
}

void BatchedEnv::restore(const BatchedEnvState& st) {
  if (st.rng.size() != envs_.size() || st.episode_seed.size() != envs_.size())
    throw std::invalid_argument("BatchedEnv::restore: state for " + std::to_string(st.rng.size()) +
                                " envs, batch has " + std::to_string(envs_.size()));
  for (size_t i = 0; i < envs_.size(); ++i) rngs_[i].set_state(st.rng[i]);
  episode_seeds_ = st.episode_seed;
  pool_.parallel_for(size(), [this](int b, int e) {
    for (int i = b; i < e; ++i) envs_[static_cast<size_t>(i)]->reset(episode_seeds_[static_cast<size_t>(i)]);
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
      if (results_[k].done) start_episode(k);
    }
  });
  return results_;
}

}  // namespace relnav
