// Checkpoints: model and optimiser state, the RNG states, step counters and the
// full run config, in one LibTorch archive written atomically.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "policy/model.h"
#include "policy/train_config.h"

namespace relnav {

struct TrainCounters {
  int64_t env_steps = 0;
  int64_t updates = 0;
  int64_t episodes = 0;
  double wall_seconds = 0;
};

struct CheckpointMeta {
  TrainConfig config;
  TrainCounters counters;
  nlohmann::json extra = nlohmann::json::object();  // env RNG state and the like
};

// Writes to a temporary beside `path`, then renames. Throws std::runtime_error.
void save_checkpoint(const std::filesystem::path& path, PolicyModel& model, torch::optim::Optimizer* opt,
                     const torch::Tensor& generator_state, const CheckpointMeta& meta);

struct LoadedCheckpoint {
  CheckpointMeta meta;
  PolicyModel model{nullptr};
  torch::Tensor generator_state;
};

// Builds the model the checkpoint's config describes and loads its weights. A
// missing, corrupt or mismatched file is a std::runtime_error naming it and
// what is wrong.
LoadedCheckpoint load_checkpoint(const std::filesystem::path& path);
// The optimiser state, into an optimiser built over the loaded model.
void load_optimizer_state(const std::filesystem::path& path, torch::optim::Optimizer* opt);
// The metadata alone.
CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path);

// The model a config describes, on the config's task.
// The name of the first weight holding NaN or infinity, or "" when all are finite.
std::string non_finite_weight(PolicyModel& model);

// Throws std::invalid_argument for a model of more than kMaxModelParameters
// (a checkpoint's config included).
inline constexpr int64_t kMaxModelParameters = 50'000'000;
PolicyModel build_model(const TrainConfig& cfg);

}  // namespace relnav
