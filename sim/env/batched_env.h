// N environments stepped together across a thread pool (EnvPool style). Env i
// owns an RNG seeded from (seed, i) that draws its episode seeds, so every
// observation is the same whatever the thread count. Episode seeds drawn here
// are below 2^63: seeds from kEvalSeedBase up are left to evaluation
// (sim/env/evaluation.h), so that held-out episodes never occur in training.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "sim/env/env.h"
#include "sim/env/evaluation.h"
#include "sim/base/rng.h"
#include "sim/base/thread_pool.h"

namespace relnav {

using EnvFactory = std::function<std::unique_ptr<Env>(int index)>;

// Where a batch stands, for checkpoints: each env's RNG, current episode and
// the actions taken in it so far (envs are deterministic, so replaying them
// restores an episode in flight exactly).
struct BatchedEnvState {
  std::vector<std::array<uint64_t, 4>> rng;
  std::vector<uint64_t> episode_seed;
  std::vector<std::vector<int>> episode_actions;  // empty: every episode at its start
  // The episodes_per_scene runs (each one's last seed) and the next to play;
  // empty: none started (an older checkpoint, or a scene per episode).
  std::vector<std::vector<uint64_t>> scene_runs;
  std::vector<int> next_run;
};

struct BatchedEnvOptions {
  // An env whose episode ends starts its next one in the same step call. Off:
  // it waits, done, for an explicit reset (evaluation, recording).
  bool autoreset = true;
};
inline constexpr BatchedEnvOptions kManualReset{false};

class BatchedEnv {
 public:
  BatchedEnv(int num_envs, const EnvFactory& make, uint64_t seed, int num_threads,
             BatchedEnvOptions options = {});

  int size() const { return static_cast<int>(envs_.size()); }
  const EnvSpec& spec() const { return envs_.front()->spec(); }
  int num_threads() const { return pool_.num_threads(); }

  // Starts a fresh episode in every env, its seed drawn from the env's RNG.
  void reset();
  // Starts episode seeds[k] in env env_ids[k] (explicit seeds: held-out
  // episodes); the envs' RNGs and seed runs are left alone.
  void reset(const std::vector<int>& env_ids, const std::vector<uint64_t>& seeds);
  // Steps env i with actions[i]. With autoreset, an env whose episode ends
  // starts its next one in the same call: reward/done/info describe the
  // finished episode, and observation(i) is already the new episode's first
  // observation.
  const std::vector<StepOutput>& step(const std::vector<int>& actions);
  // Steps only env env_ids[k], with actions[k]; output(id) is its result
  // (the others' outputs are left as they were).
  void step(const std::vector<int>& env_ids, const std::vector<int>& actions);
  // Gymnasium's next-step autoreset, for a batch made with autoreset off: env
  // i with restart[i] != 0 starts a fresh episode from its RNG (its action is
  // ignored and its output reads reward 0, not done), the others step.
  const std::vector<StepOutput>& step_or_restart(const std::vector<int>& actions,
                                                 const std::vector<uint8_t>& restart);
  // Env i's RNG reseeded with rng_seeds[i] (the constructor uses
  // derive_seed(seed, i)); the envs' episodes are left alone.
  void reseed(const std::vector<uint64_t>& rng_seeds);
  // Runs on the worker thread right after env i is reset or stepped by any
  // call above (restore aside): where to copy its observation out in parallel.
  void set_after_each(std::function<void(int env)> fn) { after_each_ = std::move(fn); }

  const StepOutput& output(int i) const { return results_[static_cast<size_t>(i)]; }

  const Observation& observation(int i) const { return envs_[static_cast<size_t>(i)]->observation(); }
  std::vector<const Observation*> observations() const;
  Env& env(int i) { return *envs_[static_cast<size_t>(i)]; }
  uint64_t episode_seed(int i) const { return episode_seeds_[static_cast<size_t>(i)]; }

  BatchedEnvState state() const;
  // Restores the RNGs and each env's current episode: reset from its seed,
  // then its actions replayed. Throws std::invalid_argument on a size
  // mismatch, and what the envs throw for actions that do not replay.
  void restore(const BatchedEnvState& st);
  // Steps taken in env i's current episode (0 at its first observation).
  int episode_step(int i) const { return static_cast<int>(actions_[static_cast<size_t>(i)].size()); }

 private:
  void start_episode(size_t i);
  void step_one(size_t i, int action);
  void done_with(size_t i) {
    if (after_each_) after_each_(static_cast<int>(i));
  }
  void check_ids(const char* what, const std::vector<int>& env_ids, size_t n) const;

  BatchedEnvOptions options_;

  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<Rng> rngs_;
  std::vector<uint64_t> episode_seeds_;
  static constexpr uint64_t kNoRun = ~uint64_t{0};  // a run not started yet
  std::vector<std::vector<uint64_t>> scene_runs_;   // env i's runs: each one's last seed
  std::vector<int> next_run_;                       // the run env i's next episode goes on
  std::vector<std::vector<int>> actions_;  // of each env's current episode
  std::vector<StepOutput> results_;
  std::function<void(int)> after_each_;
  ThreadPool pool_;
};

}  // namespace relnav
