// PPO training and held-out evaluation for every task (CleanRL's ppo.py is
// the reference; one-step episodes make it the bandit case).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>

#include "policy/checkpoint.h"
#include "policy/distributed.h"
#include "policy/model.h"
#include "policy/torch_runtime.h"
#include "policy/train_config.h"
#include "sim/task3d/outcome_3d.h"

namespace relnav {

struct TrainOptions {
  std::filesystem::path out_dir;  // config.json, metrics.csv, checkpoint.pt, snapshots/
  bool progress = true;           // a live progress line on stderr
  // Continue the run in out_dir from its checkpoint.pt (which must hold the
  // same config, threads aside) instead of starting afresh.
  bool resume = false;
  // Polled after every update; true saves checkpoint.pt and returns early.
  // With several workers, true on any of them stops all at the same update.
  std::function<bool()> should_stop;
  // This worker's place in a DD-PPO job; world_size 1 trains alone. Each
  // worker steps num_envs envs of its own (env k of rank r is global env
  // r * num_envs + k, seeded as that env of a single run), the gradients are
  // averaged over workers once per minibatch, and rank 0 alone writes to
  // out_dir. `steps` counts every worker's env steps.
  DistConfig dist;
};

struct TrainResult {
  TrainCounters counters;
  double window_success_rate = 0;  // over the last sr_window training episodes (of each worker, pooled)
  bool stopped = false;            // should_stop ended it; checkpoint.pt is the resume point
  int workers = 1;
  uint64_t weights_digest = 0;     // weights_digest() of the final weights, the same on every worker
};

// Throws std::invalid_argument for a bad config, std::runtime_error for I/O.
// checkpoint.pt holds everything the next update depends on (weights, Adam,
// the sampling generator, each env's RNG and episode, the SR window), so a
// run stopped and resumed ends with the same weights and metrics rows
// (timings aside) as one never stopped.
// Throws std::runtime_error unless the update's loss and every weight are
// finite, naming the update and whether ck_path holds the last good state
// (train() calls it after each update, before anything is saved).
void check_update_finite(const torch::Tensor& loss, PolicyModel& model, int64_t update,
                         const std::filesystem::path& ck_path);

TrainResult train(const TrainConfig& cfg, const TrainOptions& opts);

struct EvalResult {
  double success_rate = 0;
  double std_error = 0;  // sqrt(p (1 - p) / n)
  int64_t episodes = 0;
  double spl = 0;              // mean SPL (navigation tasks; 0 for the 2D choice)
  double episode_length = 0;   // mean steps per episode
  // 3D: episodes by how they ended (index: Outcome3D); zeros for the 2D choice.
  std::array<int64_t, kNumOutcomes3D> outcomes{};
};

// Sums over finished episodes, and the EvalResult they make.
struct EvalTally {
  int64_t episodes = 0, wins = 0, steps = 0;
  double spl = 0;
  std::array<int64_t, kNumOutcomes3D> outcomes{};
  void add(const StepOutput& last);  // an episode's last step
  void add_outcome(Outcome3D o) { ++outcomes[static_cast<size_t>(o)]; }
  EvalResult result() const;
};

// Episode seeds of evaluation run `seed`: kEvalSeedBase + seed * 2^32 + k, a
// range training never draws (sim/env/batched_env.h). seed < 2^31.
uint64_t eval_episode_seed(uint64_t seed, int64_t k);

// Greedy (argmax) actions unless `sample`; every episode runs to its end (a
// choice, or the step limit). Runs on the task settings of `cfg`.
EvalResult evaluate(PolicyModel& model, const TrainConfig& cfg, int64_t episodes, uint64_t seed,
                    bool sample = false);

}  // namespace relnav
