// PPO training and held-out evaluation for every task (CleanRL's ppo.py is
// the reference; one-step episodes make it the bandit case).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "policy/checkpoint.h"
#include "policy/model.h"
#include "policy/train_config.h"

namespace relnav {

struct TrainOptions {
  std::filesystem::path out_dir;  // config.json, metrics.csv, checkpoint.pt, snapshots/
  bool progress = true;           // a live progress line on stderr
};

struct TrainResult {
  TrainCounters counters;
  double window_success_rate = 0;  // over the last sr_window training episodes
};

// Throws std::invalid_argument for a bad config, std::runtime_error for I/O.
TrainResult train(const TrainConfig& cfg, const TrainOptions& opts);

struct EvalResult {
  double success_rate = 0;
  double std_error = 0;  // sqrt(p (1 - p) / n)
  int64_t episodes = 0;
};

// Episode seeds of evaluation run `seed`: kEvalSeedBase + seed * 2^32 + k, a
// range training never draws (sim/batched_env.h). seed < 2^31.
uint64_t eval_episode_seed(uint64_t seed, int64_t k);

// Greedy (argmax) actions unless `sample`. Runs on the task settings of `cfg`.
EvalResult evaluate(PolicyModel& model, const TrainConfig& cfg, int64_t episodes, uint64_t seed,
                    bool sample = false);

// Sets LibTorch's intra-op threads: n > 0 as given, 0 = every core.
void set_torch_threads(int n);

}  // namespace relnav
