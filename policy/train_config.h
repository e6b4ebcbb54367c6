// Everything needed to rerun a training run. One flat table of keys serves the
// config file (JSON object), key=value overrides on the command line, and the
// config.json written next to the run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "policy/model.h"
#include "policy/ppo.h"
#include "sim/task/task_config.h"

namespace relnav {

struct TrainConfig {
  TaskConfig task;                  // which task and its settings (sim/task/task_config.h)
  std::string model = "rgb_sg_td";
  int64_t steps = 50000;            // environment steps in all
  uint64_t seed = 1;
  int num_envs = 32;                // 32 x 2 per update: docs/training.md, "Training defaults"
  int num_steps = 2;                // rollout length per env and update
  int update_epochs = 4;
  int num_minibatches = 2;
  double lr = 1e-3;
  bool anneal_lr = true;
  // CleanRL's, but ent_coef 0.05 (docs/training.md, "Training defaults").
  PpoHyper ppo = [] {
    PpoHyper p;
    p.ent_coef = 0.05;
    return p;
  }();
  int threads = 0;                  // 0 = all cores
  // The rollout's batch and each minibatch are split into this many parts whose
  // forward and backward passes run side by side on the threads, one LibTorch
  // thread each. Results depend on shards, never on threads; 1 = no split.
  int shards = 1;
  int sr_window = 500;              // episodes in the success-rate window
  int64_t snapshot_every = 0;       // env steps between kept checkpoints; 0 = none
  int64_t checkpoint_every = 5000;  // env steps between rewrites of checkpoint.pt (resume points); 0 = end only
  ModelConfig net;                  // sizes; task fields are filled from the env

  int64_t batch_size() const { return static_cast<int64_t>(num_envs) * num_steps; }
  // Roughly what a run of this config holds in memory (docs/training.md,
  // "Bounds"); train refuses one that exceeds the machine's available memory.
  struct MemoryEstimate {
    double rollout = 0, envs = 0, learner = 0, base = 0;  // bytes
    double total() const { return rollout + envs + learner + base; }
  };
  MemoryEstimate memory_estimate() const;
  // Throws std::invalid_argument naming the key at fault.
  void validate() const;
  // net with the task's fields (vocabulary, actions, image size, depth)
  // filled in: the model build_model() makes.
  ModelConfig filled_net() const;
};

// Sets one key from its text form; throws std::invalid_argument for an unknown
// key or a value that does not parse.
void set_config_value(TrainConfig* cfg, const std::string& key, const std::string& value);
// "key=value"
void apply_override(TrainConfig* cfg, const std::string& assignment);
void apply_json(TrainConfig* cfg, const nlohmann::json& j);
nlohmann::json config_to_json(const TrainConfig& cfg);

// What a run of `task` starts from before its keys are applied: TrainConfig{}
// with `task` for a one-step choice; for a navigation task the fast 3D recipe
// (docs/training.md, "Defaults per task"), its task keys included.
TrainConfig default_config_for(const TaskConfig& task);
// A run's config from keys as a user writes them (a config file, a sweep's
// merged keys): the defaults of the task they name (`task`, else the 2D
// task), then the keys. A checkpoint's config.json holds every key and is
// read with apply_json on TrainConfig{} instead.
TrainConfig config_from_json(const nlohmann::json& j);
std::vector<std::string> config_keys();

}  // namespace relnav
