// PPO training for every task (CleanRL's ppo.py is the reference; one-step
// episodes make it the bandit case). Held-out evaluation is policy/evaluate.h,
// the state a run resumes from policy/resume_state.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "policy/checkpoint.h"
#include "policy/distributed.h"
#include "policy/evaluate.h"
#include "policy/model.h"
#include "policy/torch_runtime.h"
#include "policy/train_config.h"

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
  // Called by the writer (rank 0) once out_dir exists, before anything is
  // written into it: where the command line locks the folder. Throws to refuse.
  std::function<void()> claim_out_dir;
};

struct TrainResult {
  TrainCounters counters;
  double window_success_rate = 0;  // over the last sr_window training episodes (of each worker, pooled)
  bool stopped = false;            // should_stop ended it; checkpoint.pt is the resume point
  int workers = 1;
  uint64_t weights_digest = 0;     // weights_digest() of the final weights, the same on every worker
};

// Throws std::runtime_error unless the update's loss and every weight are
// finite, naming the update and whether ck_path holds the last good state
// (train() calls it after each update, before anything is saved).
void check_update_finite(const torch::Tensor& loss, PolicyModel& model, int64_t update,
                         const std::filesystem::path& ck_path);

// Throws std::invalid_argument for a bad config, std::runtime_error for I/O.
// checkpoint.pt holds everything the next update depends on (weights, Adam,
// the sampling generator, each env's RNG and episode, the SR window), so a
// run stopped and resumed ends with the same weights and metrics rows
// (timings aside) as one never stopped.
TrainResult train(const TrainConfig& cfg, const TrainOptions& opts);

}  // namespace relnav
