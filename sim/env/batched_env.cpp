#include "sim/env/batched_env.h"

#include <numeric>
#include <stdexcept>
#include <string>

namespace relnav {

BatchedEnv::BatchedEnv(int num_envs, const EnvFactory& make, uint64_t seed, int num_threads,
                       BatchedEnvOptions options)
    : options_(options), pool_(num_threads) {
  if (num_envs <= 0) throw std::invalid_argument("BatchedEnv: num_envs must be positive");
  for (int i = 0; i < num_envs; ++i) {
    envs_.push_back(make(i));
    if (!envs_.back()) throw std::invalid_argument("BatchedEnv: factory returned no env");
    rngs_.emplace_back(derive_seed(seed, static_cast<uint64_t>(i)));
  }
  results_.resize(static_cast<size_t>(num_envs));
  episode_seeds_.resize(static_cast<size_t>(num_envs));
  scene_runs_.resize(static_cast<size_t>(num_envs));
  next_run_.resize(static_cast<size_t>(num_envs), 0);
  actions_.resize(static_cast<size_t>(num_envs));
}

void BatchedEnv::start_episode(size_t i) {
  // K = episodes_per_scene runs of K seeds that share a scene, played
  // round-robin, so that K episodes in a row see K scenes: each run goes on
  // with its next seed, or a fresh one starts from the RNG (a multiple of K,
  // below kEvalSeedBase).
  const uint64_t k = static_cast<uint64_t>(envs_[i]->spec().episodes_per_scene);
  std::vector<uint64_t>& runs = scene_runs_[i];
  if (runs.size() != k) runs.assign(k, kNoRun), next_run_[i] = 0;
  uint64_t& run = runs[static_cast<size_t>(next_run_[i])];
  run = run == kNoRun || run % k == k - 1 ? (rngs_[i].next_u64() >> 1) / k * k : run + 1;
  episode_seeds_[i] = run;
  next_run_[i] = static_cast<int>((static_cast<uint64_t>(next_run_[i]) + 1) % k);
  actions_[i].clear();
  envs_[i]->reset(episode_seeds_[i]);
}

void BatchedEnv::step_one(size_t i, int action) {
  results_[i] = envs_[i]->step(action);
  actions_[i].push_back(action);
  if (results_[i].done && options_.autoreset) start_episode(i);
  done_with(i);
}

void BatchedEnv::reset() {
  pool_.parallel_for(size(), [this](int b, int e) {
    for (int i = b; i < e; ++i) {
      start_episode(static_cast<size_t>(i));
      done_with(static_cast<size_t>(i));
    }
  });
}

void BatchedEnv::check_ids(const char* what, const std::vector<int>& env_ids, size_t n) const {
  if (env_ids.size() != n)
    throw std::invalid_argument(std::string("BatchedEnv::") + what + ": " + std::to_string(n) + " values for " +
                                std::to_string(env_ids.size()) + " env ids");
  std::vector<uint8_t> used(envs_.size(), 0);
  for (int id : env_ids) {
    if (id < 0 || id >= size())
      throw std::invalid_argument(std::string("BatchedEnv::") + what + ": env id " + std::to_string(id) +
                                  " outside 0.." + std::to_string(size() - 1));
    if (used[static_cast<size_t>(id)]++)
      throw std::invalid_argument(std::string("BatchedEnv::") + what + ": env id " + std::to_string(id) + " twice");
  }
}

void BatchedEnv::reset(const std::vector<int>& env_ids, const std::vector<uint64_t>& seeds) {
  check_ids("reset", env_ids, seeds.size());
  pool_.parallel_for(static_cast<int>(env_ids.size()), [&](int b, int e) {
    for (int k = b; k < e; ++k) {
      const size_t i = static_cast<size_t>(env_ids[static_cast<size_t>(k)]);
      episode_seeds_[i] = seeds[static_cast<size_t>(k)];
      actions_[i].clear();
      envs_[i]->reset(episode_seeds_[i]);
      done_with(i);
    }
  });
}

void BatchedEnv::step(const std::vector<int>& env_ids, const std::vector<int>& actions) {
  check_ids("step", env_ids, actions.size());
  pool_.parallel_for(static_cast<int>(env_ids.size()), [&](int b, int e) {
    for (int k = b; k < e; ++k) {
      step_one(static_cast<size_t>(env_ids[static_cast<size_t>(k)]), actions[static_cast<size_t>(k)]);
    }
  });
}

const std::vector<StepOutput>& BatchedEnv::step_or_restart(const std::vector<int>& actions,
                                                           const std::vector<uint8_t>& restart) {
  if (static_cast<int>(actions.size()) != size() || static_cast<int>(restart.size()) != size())
    throw std::invalid_argument("BatchedEnv::step_or_restart: " + std::to_string(actions.size()) + " actions and " +
                                std::to_string(restart.size()) + " restart flags for " + std::to_string(size()) +
                                " envs");
  pool_.parallel_for(size(), [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const auto k = static_cast<size_t>(i);
      if (!restart[k]) {
        step_one(k, actions[k]);
        continue;
      }
      start_episode(k);
      results_[k] = StepOutput{};
      results_[k].observation = &envs_[k]->observation();
      results_[k].info.episode_seed = episode_seeds_[k];
      done_with(k);
    }
  });
  return results_;
}

void BatchedEnv::reseed(const std::vector<uint64_t>& rng_seeds) {
  if (rng_seeds.size() != envs_.size())
    throw std::invalid_argument("BatchedEnv::reseed: " + std::to_string(rng_seeds.size()) + " seeds for " +
                                std::to_string(envs_.size()) + " envs");
  for (size_t i = 0; i < envs_.size(); ++i) rngs_[i].reseed(rng_seeds[i]);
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
  st.episode_actions = actions_;
  st.scene_runs = scene_runs_;
  st.next_run = next_run_;
  return st;
}

void BatchedEnv::restore(const BatchedEnvState& st) {
  if (st.rng.size() != envs_.size() || st.episode_seed.size() != envs_.size() ||
      (!st.episode_actions.empty() && st.episode_actions.size() != envs_.size()) ||
      (!st.scene_runs.empty() && (st.scene_runs.size() != envs_.size() || st.next_run.size() != envs_.size())))
    throw std::invalid_argument("BatchedEnv::restore: state for " + std::to_string(st.rng.size()) +
                                " envs, batch has " + std::to_string(envs_.size()));
  for (size_t i = 0; i < st.scene_runs.size(); ++i) {
    const int next = st.next_run[i];
    if (next < 0 || (next > 0 && static_cast<size_t>(next) >= st.scene_runs[i].size()))
      throw std::invalid_argument("BatchedEnv::restore: env " + std::to_string(i) + "'s next_run " +
                                  std::to_string(next) + " is outside its scene runs");
  }
  for (size_t i = 0; i < envs_.size(); ++i) {
    rngs_[i].set_state(st.rng[i]);
    scene_runs_[i] = st.scene_runs.empty() ? std::vector<uint64_t>{} : st.scene_runs[i];
    next_run_[i] = st.scene_runs.empty() ? 0 : st.next_run[i];
  }
  std::vector<int> all(envs_.size());
  std::iota(all.begin(), all.end(), 0);
  reset(all, st.episode_seed);
  if (st.episode_actions.empty()) return;
  pool_.parallel_for(size(), [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const auto k = static_cast<size_t>(i);
      for (int a : st.episode_actions[k]) {
        results_[k] = envs_[k]->step(a);
        if (results_[k].done)
          throw std::invalid_argument("BatchedEnv::restore: env " + std::to_string(i) +
                                      "'s episode ended while replaying its actions");
      }
      actions_[k] = st.episode_actions[k];
    }
  });
}

const std::vector<StepOutput>& BatchedEnv::step(const std::vector<int>& actions) {
  if (static_cast<int>(actions.size()) != size())
    throw std::invalid_argument("BatchedEnv::step: " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(size()) + " envs");
  pool_.parallel_for(size(), [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      step_one(static_cast<size_t>(i), actions[static_cast<size_t>(i)]);
    }
  });
  return results_;
}

}  // namespace relnav
