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
#include <memory>

#include "sim/env.h"
#include "sim/env_2d.h"
#include "sim/env_3d.h"
#include "sim/scene_2d.h"

namespace relnav {

struct TrainConfig {
  std::string task = "2d";  // 2d (one-step choice) or 3d (navigate and choose)
  std::string model = "rgb_sg_td";
  Env2DConfig env2d;
  Env3DConfig env3d = [] {  // its distractor count follows `distractors`
    Env3DConfig c;
    c.scene.num_distractors = 0;
    return c;
  }();
  // Kept as given, parsed into env2d's range; the 3D scene takes one count
  // ("N" or "N:N"), so a 3d run refuses a range.
  std::string distractors = "0:0";
  std::string dummy_types = "1";
  int64_t steps = 50000;            // environment steps in all
  uint64_t seed = 1;
  // 32 x 2 = 64 samples an update in minibatches of 32: for the one-step 2D
  // task this learned as fast per env step as 16 x 4 in minibatches of 16 and
  // ran 1.4x faster (rgb_sg_td, 0:75 distractors: SR 0.998 after 4k steps, 79 s).
  int num_envs = 32;
  int num_steps = 2;                // rollout length per env and update
  int update_epochs = 4;
  int num_minibatches = 2;
  double lr = 1e-3;
  bool anneal_lr = true;
  // CleanRL's hyper-parameters but for the entropy bonus: at its 0.01 the
  // graph models on the 0-75 distractor task went deterministic at a partial
  // solution on 4 of 12 runs (rgb_sg_td eval SR 0.746 on seeds 2 and 3, 10k
  // steps); at 0.05 rgb_sg_td reached eval SR 1.000 on seeds 2, 3, 4 and 5.
  PpoHyper ppo = [] {
    PpoHyper p;
    p.ent_coef = 0.05;
    return p;
  }();
  int threads = 0;                  // 0 = all cores
  int sr_window = 500;              // episodes in the success-rate window
  int64_t snapshot_every = 0;       // env steps between kept checkpoints; 0 = none
  int64_t checkpoint_every = 5000;  // env steps between rewrites of checkpoint.pt (resume points); 0 = end only
  ModelConfig net;                  // sizes; task fields are filled from the env

  int64_t batch_size() const { return static_cast<int64_t>(num_envs) * num_steps; }
  // Throws std::invalid_argument naming the key at fault.
  void validate() const;
};

// Sets one key from its text form; throws std::invalid_argument for an unknown
// key or a value that does not parse.
void set_config_value(TrainConfig* cfg, const std::string& key, const std::string& value);
// "key=value"
void apply_override(TrainConfig* cfg, const std::string& assignment);
void apply_json(TrainConfig* cfg, const nlohmann::json& j);
nlohmann::json config_to_json(const TrainConfig& cfg);
std::vector<std::string> config_keys();

// The task a (validated) config describes: its spec, and a fresh env of it.
EnvSpec task_spec(const TrainConfig& cfg);
std::unique_ptr<Env> make_task_env(const TrainConfig& cfg);

}  // namespace relnav
