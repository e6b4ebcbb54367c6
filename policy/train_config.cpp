#include "policy/train_config.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "sim/base/limits.h"

namespace relnav {

using nlohmann::json;

namespace {

using Field = ConfigKey<TrainConfig>;

// A task key, reached through TrainConfig::task.
Field task_field(const ConfigKey<TaskConfig>& k) {
  return {k.key, [set = k.set](TrainConfig& c, const std::string& key, const std::string& v) { set(c.task, key, v); },
          [get = k.get](const TrainConfig& c) { return get(c.task); }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = [] {
    const auto& task_keys = task_config_keys();
    // The task's keys, with "model" after "task" (the documented order).
    std::vector<Field> f = {task_field(task_keys.front()),
                            {"model", [](TrainConfig& c, const std::string&, const std::string& v) { c.model = v; },
                             [](const TrainConfig& c) { return json(c.model); }},
                            {"memory", [](TrainConfig& c, const std::string&, const std::string& v) { c.net.memory = v; },
                             [](const TrainConfig& c) { return json(c.net.memory); }},
                            {"rgbd_encoder",
                             [](TrainConfig& c, const std::string&, const std::string& v) { c.net.rgbd_encoder = v; },
                             [](const TrainConfig& c) { return json(c.net.rgbd_encoder); }}};
    for (size_t i = 1; i < task_keys.size(); ++i) f.push_back(task_field(task_keys[i]));
    const std::vector<Field> train = {
        scalar_key<TrainConfig>("steps", RELNAV_MEMBER(steps)),
        scalar_key<TrainConfig>("seed", RELNAV_MEMBER(seed)),
        scalar_key<TrainConfig>("num_envs", RELNAV_MEMBER(num_envs)),
        scalar_key<TrainConfig>("num_steps", RELNAV_MEMBER(num_steps)),
        scalar_key<TrainConfig>("update_epochs", RELNAV_MEMBER(update_epochs)),
        scalar_key<TrainConfig>("num_minibatches", RELNAV_MEMBER(num_minibatches)),
        scalar_key<TrainConfig>("lr", RELNAV_MEMBER(lr)),
        scalar_key<TrainConfig>("anneal_lr", RELNAV_MEMBER(anneal_lr)),
        scalar_key<TrainConfig>("gamma", RELNAV_MEMBER(ppo.gamma)),
        scalar_key<TrainConfig>("gae_lambda", RELNAV_MEMBER(ppo.gae_lambda)),
        scalar_key<TrainConfig>("clip_coef", RELNAV_MEMBER(ppo.clip_coef)),
        scalar_key<TrainConfig>("clip_vloss", RELNAV_MEMBER(ppo.clip_vloss)),
        scalar_key<TrainConfig>("norm_adv", RELNAV_MEMBER(ppo.norm_adv)),
        scalar_key<TrainConfig>("ent_coef", RELNAV_MEMBER(ppo.ent_coef)),
        scalar_key<TrainConfig>("vf_coef", RELNAV_MEMBER(ppo.vf_coef)),
        scalar_key<TrainConfig>("max_grad_norm", RELNAV_MEMBER(ppo.max_grad_norm)),
        scalar_key<TrainConfig>("threads", RELNAV_MEMBER(threads)),
        scalar_key<TrainConfig>("shards", RELNAV_MEMBER(shards)),
        scalar_key<TrainConfig>("sr_window", RELNAV_MEMBER(sr_window)),
        scalar_key<TrainConfig>("snapshot_every", RELNAV_MEMBER(snapshot_every)),
        scalar_key<TrainConfig>("checkpoint_every", RELNAV_MEMBER(checkpoint_every)),
        {"cnn_widths",
         [](TrainConfig& c, const std::string& k, const std::string& v) {
           c.net.resnet.widths = parse_int_list_value(k, v);
         },
         [](const TrainConfig& c) { return json(int_list_text(c.net.resnet.widths)); }},
        scalar_key<TrainConfig>("cnn_blocks", RELNAV_MEMBER(net.resnet.blocks_per_stage)),
        scalar_key<TrainConfig>("cnn_pool_grid", RELNAV_MEMBER(net.resnet.pool_grid)),
        scalar_key<TrainConfig>("cnn_out", RELNAV_MEMBER(net.resnet.out_dim)),
        scalar_key<TrainConfig>("memory_dim", RELNAV_MEMBER(net.memory_dim)),
        scalar_key<TrainConfig>("node_dim", RELNAV_MEMBER(net.node_dim)),
        scalar_key<TrainConfig>("gnn_hidden", RELNAV_MEMBER(net.gnn_hidden)),
        scalar_key<TrainConfig>("gnn_layers", RELNAV_MEMBER(net.gnn_layers)),
        scalar_key<TrainConfig>("gnn_heads", RELNAV_MEMBER(net.gnn_heads)),
        scalar_key<TrainConfig>("ln_hidden", RELNAV_MEMBER(net.ln_hidden)),
        scalar_key<TrainConfig>("ln_layers", RELNAV_MEMBER(net.ln_layers)),
        scalar_key<TrainConfig>("ln_heads", RELNAV_MEMBER(net.ln_heads)),
        scalar_key<TrainConfig>("goal_dim", RELNAV_MEMBER(net.goal_dim)),
        scalar_key<TrainConfig>("head_hidden", RELNAV_MEMBER(net.head_hidden)),
    };
    f.insert(f.end(), train.begin(), train.end());
    return f;
  }();
  return kFields;
}

}  // namespace

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const Field& f : fields()) keys.push_back(f.key);
  return keys;
}

void set_config_value(TrainConfig* cfg, const std::string& key, const std::string& value) {
  if (key.find('\0') != std::string::npos || value.find('\0') != std::string::npos)
    throw std::invalid_argument(config_key_text(key) + ": a NUL character in the key or its value");
  for (const Field& f : fields()) {
    if (key == f.key) {
      f.set(*cfg, key, value);
      return;
    }
  }
  std::string known;
  for (const Field& f : fields()) known += (known.empty() ? "" : ", ") + std::string(f.key);
  throw std::invalid_argument("unknown config key '" + key + "' (known: " + known + ")");
}

void apply_override(TrainConfig* cfg, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("override '" + assignment + "' is not key=value");
  set_config_value(cfg, assignment.substr(0, eq), assignment.substr(eq + 1));
}

void apply_json(TrainConfig* cfg, const json& j) {
  if (!j.is_object()) throw std::invalid_argument("config must be a JSON object of key: value");
  // Each key takes its own JSON type (docs/training.md, "Checks"): a number is
  // never read from a string, nor a string from a list.
  const json types = config_to_json(*cfg);
  for (const auto& [key, value] : j.items()) {
    const auto want = types.find(key);
    if (want != types.end()) {
      const bool counts = key == "distractors" || key == "dummy_types" || key == "rooms";  // "4" or 4
      const bool ok = want->is_boolean()  ? value.is_boolean()
                      : want->is_number() ? value.is_number()
                                          : value.is_string() || (counts && value.is_number_unsigned());
      if (!ok)
        throw std::invalid_argument("config key '" + key + "' takes " +
                                    (want->is_boolean() ? "true or false" : want->is_number() ? "a number" : "a string") +
                                    ", not " + value.type_name() + " " + printable(value.dump()));
    }
    set_config_value(cfg, key, value.is_string() ? value.get<std::string>() : value.dump());
  }
}

TrainConfig default_config_for(const TaskConfig& task) {
  TrainConfig c;
  c.task = task.standard_setting();
  if (!task.has_navigation()) return c;
  // The learner: the image encoder sized for 64 px, two shards on two cores,
  // half CleanRL's epochs at twice its lr (how they were chosen:
  // bench/results/README.md, "Learning speed").
  c.net.resnet.widths = {16, 32, 64};
  c.net.resnet.blocks_per_stage = 1;
  c.net.resnet.pool_grid = 2;
  c.net.rgbd_encoder = "fused";
  c.shards = 2;
  c.steps = 300000;
  c.num_envs = 16;
  c.num_steps = 32;
  c.num_minibatches = 4;
  c.update_epochs = 2;
  c.lr = 5e-4;
  c.ppo.ent_coef = 0.01;
  return c;
}

TrainConfig config_from_json(const json& j) {
  TaskConfig task;
  if (j.is_object() && j.contains("task") && j.at("task").is_string())
    set_task_config_value(&task, "task", j.at("task").get<std::string>());
  TrainConfig cfg = default_config_for(task);
  apply_json(&cfg, j);
  return cfg;
}

json config_to_json(const TrainConfig& cfg) {
  json j = json::object();
  for (const Field& f : fields()) j[f.key] = f.get(cfg);
  return j;
}

void TrainConfig::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  const ModelSpec spec = model_spec(model);  // throws with the list of names
  task.validate();
  if (!task.has_depth() && spec.depth)
    fail("config key 'model': " + model + " reads depth, which the 2d task has not (use task=3d)");
  if (steps < 1 || steps > kMaxTrainSteps)
    fail("config key 'steps' must be 1.." + std::to_string(kMaxTrainSteps));
  if (num_envs < 1 || num_envs > kMaxEnvs) fail("config key 'num_envs' must be 1.." + std::to_string(kMaxEnvs));
  if (num_steps < 1 || num_steps > kMaxRolloutSteps)
    fail("config key 'num_steps' must be 1.." + std::to_string(kMaxRolloutSteps));
  if (update_epochs < 1 || update_epochs > kMaxUpdateEpochs)
    fail("config key 'update_epochs' must be 1.." + std::to_string(kMaxUpdateEpochs));
  if (num_minibatches < 1 || num_minibatches > batch_size())
    fail("config key 'num_minibatches' must be 1..num_envs*num_steps");
  if (net.memory != "none" && net.memory != "gru")
    fail("config key 'memory': unknown memory '" + printable(net.memory) + "' (none or gru)");
  // A recurrent minibatch is whole env sequences.
  if (net.memory != "none" && num_envs % num_minibatches != 0)
    fail("config key 'num_minibatches' must divide num_envs with memory=" + net.memory + " (minibatches of whole envs)");
  if (net.rgbd_encoder != "separate" && net.rgbd_encoder != "fused")
    fail("config key 'rgbd_encoder': unknown value '" + printable(net.rgbd_encoder) + "' (separate or fused)");
  if (net.memory_dim < 1 || net.memory_dim > 4096) fail("config key 'memory_dim' must be 1..4096");
  if (!(lr > 0 && lr <= 1)) fail("config key 'lr' must be in (0, 1]");
  if (!(ppo.ent_coef >= 0 && ppo.ent_coef <= 10)) fail("config key 'ent_coef' must be in [0, 10]");
  if (!(ppo.vf_coef >= 0 && ppo.vf_coef <= 10)) fail("config key 'vf_coef' must be in [0, 10]");
  if (!(ppo.gamma >= 0 && ppo.gamma <= 1)) fail("config key 'gamma' must be in [0, 1]");
  if (!(ppo.gae_lambda >= 0 && ppo.gae_lambda <= 1)) fail("config key 'gae_lambda' must be in [0, 1]");
  if (!(ppo.clip_coef > 0 && ppo.clip_coef <= 10)) fail("config key 'clip_coef' must be in (0, 10]");
  if (!(ppo.max_grad_norm > 0 && ppo.max_grad_norm <= 1e6)) fail("config key 'max_grad_norm' must be in (0, 1e6]");
  if (threads < 0 || threads > kMaxThreads)
    fail("config key 'threads' must be 0.." + std::to_string(kMaxThreads) + " (0: one per core)");
  // Every part of a rollout batch and of a minibatch holds at least one env or row.
  const int64_t mb_rows = net.memory != "none" ? num_envs / num_minibatches : batch_size() / num_minibatches;
  if (shards < 1 || shards > kMaxThreads || shards > num_envs || shards > mb_rows)
    fail("config key 'shards' must be 1.." + std::to_string(std::min<int64_t>({kMaxThreads, num_envs, mb_rows})) +
         " (at most num_envs and the " + (net.memory != "none" ? "envs" : "rows") + " of a minibatch)");
  if (sr_window < 1 || sr_window > kMaxSrWindow) fail("config key 'sr_window' must be 1.." + std::to_string(kMaxSrWindow));
  if (snapshot_every < 0) fail("config key 'snapshot_every' must be >= 0");
  if (checkpoint_every < 0) fail("config key 'checkpoint_every' must be >= 0");
  // The model as build_model() will make it, checked here so that a bad
  // model key fails before anything touches the disk.
  filled_net().validate();
}

TrainConfig::MemoryEstimate TrainConfig::memory_estimate() const {
  const EnvSpec spec = task.spec();
  const double pixels = static_cast<double>(spec.width) * spec.height;
  const double channels = 3 + (spec.has_depth ? 1 : 0);
  MemoryEstimate m;
  // Each stored step: the RGB image as bytes, depth as floats, the graph.
  m.rollout = static_cast<double>(batch_size()) * (pixels * (3 + (spec.has_depth ? 4 : 0)) + 4096);
  m.envs = num_envs * env_memory_estimate(spec);
  // A minibatch as float input and the first ResNet stage's activations
  // kept for backward.
  const double rows = static_cast<double>(batch_size()) / num_minibatches;
  const double first = net.resnet.widths.empty() ? 32 : net.resnet.widths.front();
  m.learner = rows * pixels * 4 * (channels + 2 * first);
  m.base = 512.0 * (1 << 20);  // LibTorch, the model and its optimizer state
  return m;
}

ModelConfig TrainConfig::filled_net() const {
  ModelConfig filled = net;
  const ModelConfig from_task = model_config_for(task.spec());
  filled.vocab_size = from_task.vocab_size;
  filled.num_actions = from_task.num_actions;
  filled.image_height = from_task.image_height;
  filled.image_width = from_task.image_width;
  filled.has_depth = from_task.has_depth;
  filled.goal_room = from_task.goal_room;
  filled.doorway_category = from_task.doorway_category;
  return filled;
}

}  // namespace relnav
