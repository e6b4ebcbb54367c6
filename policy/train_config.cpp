#include "policy/train_config.h"

#include <cerrno>
#include <cstdlib>
#include <functional>
#include <type_traits>
#include <stdexcept>

namespace relnav {

using nlohmann::json;

namespace {

[[noreturn]] void bad_value(const std::string& key, const std::string& v, const char* want) {
  throw std::invalid_argument("config key '" + key + "': '" + v + "' is not " + want);
}

int64_t to_int(const std::string& key, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || errno != 0 || *end != '\0') bad_value(key, v, "an integer");
  return x;
}
double to_double(const std::string& key, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || errno != 0 || *end != '\0') bad_value(key, v, "a number");
  return x;
}
bool to_bool(const std::string& key, const std::string& v) {
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  bad_value(key, v, "true or false");
}
std::vector<int> to_int_list(const std::string& key, const std::string& v) {
  std::vector<int> out;
  size_t start = 0;
  while (start <= v.size()) {
    const size_t comma = v.find(',', start);
    out.push_back(static_cast<int>(to_int(key, v.substr(start, comma - start))));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}
std::string list_text(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

struct Field {
  const char* key;
  std::function<void(TrainConfig&, const std::string&, const std::string&)> set;
  std::function<json(const TrainConfig&)> get;
};

template <typename T>
T parse_as(const std::string& key, const std::string& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return to_bool(key, v);
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(to_int(key, v));
  } else {
    return static_cast<T>(to_double(key, v));
  }
}

// `ref` is a generic lambda returning the member, for const and mutable configs.
template <typename Ref>
Field scalar(const char* key, Ref ref) {
  return {key,
          [ref](TrainConfig& c, const std::string& k, const std::string& v) {
            auto& m = ref(c);
            m = parse_as<std::decay_t<decltype(m)>>(k, v);
          },
          [ref](const TrainConfig& c) { return json(ref(c)); }};
}

#define RELNAV_MEMBER(expr) [](auto& c) -> auto& { return c.expr; }

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = {
      {"task", [](TrainConfig& c, const std::string&, const std::string& v) { c.task = v; },
       [](const TrainConfig& c) { return json(c.task); }},
      {"model", [](TrainConfig& c, const std::string&, const std::string& v) { c.model = v; },
       [](const TrainConfig& c) { return json(c.model); }},
      {"distractors",
       [](TrainConfig& c, const std::string&, const std::string& v) {
         parse_distractor_range(v, &c.env2d.min_distractors, &c.env2d.max_distractors);
         c.env3d.scene.num_distractors = c.env2d.max_distractors;
         c.distractors = v;
       },
       [](const TrainConfig& c) { return json(c.distractors); }},
      {"dummy_types",
       [](TrainConfig& c, const std::string&, const std::string& v) {
         c.env2d.dummy_types = parse_dummy_types(v);
         c.dummy_types = v;
       },
       [](const TrainConfig& c) { return json(c.dummy_types); }},
      // The image size is one setting for either task.
      {"width",
       [](TrainConfig& c, const std::string& k, const std::string& v) {
         c.env2d.width = c.env3d.scene.width = static_cast<int>(to_int(k, v));
       },
       [](const TrainConfig& c) { return json(c.task == "3d" ? c.env3d.scene.width : c.env2d.width); }},
      {"height",
       [](TrainConfig& c, const std::string& k, const std::string& v) {
         c.env2d.height = c.env3d.scene.height = static_cast<int>(to_int(k, v));
       },
       [](const TrainConfig& c) { return json(c.task == "3d" ? c.env3d.scene.height : c.env2d.height); }},
      // 3D task only (task=3d).
      {"furniture", [](TrainConfig& c, const std::string&, const std::string& v) { c.env3d.scene.furniture = v; },
       [](const TrainConfig& c) { return json(c.env3d.scene.furniture); }},
      scalar("hfov", RELNAV_MEMBER(env3d.scene.hfov_deg)),
      scalar("max_episode_steps", RELNAV_MEMBER(env3d.max_episode_steps)),
      scalar("success_reward", RELNAV_MEMBER(env3d.success_reward)),
      scalar("failure_penalty", RELNAV_MEMBER(env3d.failure_penalty)),
      scalar("time_penalty", RELNAV_MEMBER(env3d.time_penalty)),
      scalar("timeout_penalty", RELNAV_MEMBER(env3d.timeout_penalty)),
      scalar("shaping_scale", RELNAV_MEMBER(env3d.shaping_scale)),
      scalar("curriculum_start_prob", RELNAV_MEMBER(env3d.curriculum_start_prob)),
      scalar("curriculum_start_distance", RELNAV_MEMBER(env3d.curriculum_start_distance)),
      scalar("steps", RELNAV_MEMBER(steps)),
      scalar("seed", RELNAV_MEMBER(seed)),
      scalar("num_envs", RELNAV_MEMBER(num_envs)),
      scalar("num_steps", RELNAV_MEMBER(num_steps)),
      scalar("update_epochs", RELNAV_MEMBER(update_epochs)),
      scalar("num_minibatches", RELNAV_MEMBER(num_minibatches)),
      scalar("lr", RELNAV_MEMBER(lr)),
      scalar("anneal_lr", RELNAV_MEMBER(anneal_lr)),
      scalar("gamma", RELNAV_MEMBER(ppo.gamma)),
      scalar("gae_lambda", RELNAV_MEMBER(ppo.gae_lambda)),
      scalar("clip_coef", RELNAV_MEMBER(ppo.clip_coef)),
      scalar("clip_vloss", RELNAV_MEMBER(ppo.clip_vloss)),
      scalar("norm_adv", RELNAV_MEMBER(ppo.norm_adv)),
      scalar("ent_coef", RELNAV_MEMBER(ppo.ent_coef)),
      scalar("vf_coef", RELNAV_MEMBER(ppo.vf_coef)),
      scalar("max_grad_norm", RELNAV_MEMBER(ppo.max_grad_norm)),
      scalar("threads", RELNAV_MEMBER(threads)),
      scalar("sr_window", RELNAV_MEMBER(sr_window)),
      scalar("snapshot_every", RELNAV_MEMBER(snapshot_every)),
      scalar("checkpoint_every", RELNAV_MEMBER(checkpoint_every)),
      {"cnn_widths",
       [](TrainConfig& c, const std::string& k, const std::string& v) { c.net.resnet.widths = to_int_list(k, v); },
       [](const TrainConfig& c) { return json(list_text(c.net.resnet.widths)); }},
      scalar("cnn_blocks", RELNAV_MEMBER(net.resnet.blocks_per_stage)),
      scalar("cnn_pool_grid", RELNAV_MEMBER(net.resnet.pool_grid)),
      scalar("cnn_out", RELNAV_MEMBER(net.resnet.out_dim)),
      scalar("node_dim", RELNAV_MEMBER(net.node_dim)),
      scalar("gnn_hidden", RELNAV_MEMBER(net.gnn_hidden)),
      scalar("gnn_layers", RELNAV_MEMBER(net.gnn_layers)),
      scalar("gnn_heads", RELNAV_MEMBER(net.gnn_heads)),
      scalar("ln_hidden", RELNAV_MEMBER(net.ln_hidden)),
      scalar("ln_layers", RELNAV_MEMBER(net.ln_layers)),
      scalar("ln_heads", RELNAV_MEMBER(net.ln_heads)),
      scalar("goal_dim", RELNAV_MEMBER(net.goal_dim)),
      scalar("head_hidden", RELNAV_MEMBER(net.head_hidden)),
  };
  return kFields;
}

}  // namespace

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const Field& f : fields()) keys.push_back(f.key);
  return keys;
}

void set_config_value(TrainConfig* cfg, const std::string& key, const std::string& value) {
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
  for (const auto& [key, value] : j.items())
    set_config_value(cfg, key, value.is_string() ? value.get<std::string>() : value.dump());
}

json config_to_json(const TrainConfig& cfg) {
  json j = json::object();
  for (const Field& f : fields()) j[f.key] = f.get(cfg);
  return j;
}

void TrainConfig::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (task != "2d" && task != "3d") fail("config key 'task': unknown task '" + task + "' (known: 2d, 3d)");
  const ModelSpec spec = model_spec(model);  // throws with the list of names
  if (task == "2d") {
    env2d.validate();
    if (spec.depth) fail("config key 'model': " + model + " reads depth, which the 2d task has not (use task=3d)");
  } else {
    if (env2d.min_distractors != env2d.max_distractors)
      fail("config key 'distractors': the 3d task takes one count, not the range '" + distractors + "'");
    try {
      env3d.validate();
    } catch (const std::invalid_argument& e) {
      fail(std::string("task 3d: ") + e.what());
    }
  }
  if (steps < 1) fail("config key 'steps' must be at least 1");
  if (num_envs < 1 || num_envs > 4096) fail("config key 'num_envs' must be 1..4096");
  if (num_steps < 1) fail("config key 'num_steps' must be at least 1");
  if (update_epochs < 1) fail("config key 'update_epochs' must be at least 1");
  if (num_minibatches < 1 || num_minibatches > batch_size())
    fail("config key 'num_minibatches' must be 1..num_envs*num_steps");
  if (!(lr > 0)) fail("config key 'lr' must be positive");
  if (!(ppo.gamma >= 0 && ppo.gamma <= 1)) fail("config key 'gamma' must be in [0, 1]");
  if (!(ppo.gae_lambda >= 0 && ppo.gae_lambda <= 1)) fail("config key 'gae_lambda' must be in [0, 1]");
  if (!(ppo.clip_coef > 0)) fail("config key 'clip_coef' must be positive");
  if (!(ppo.max_grad_norm > 0)) fail("config key 'max_grad_norm' must be positive");
  if (threads < 0) fail("config key 'threads' must be >= 0");
  if (sr_window < 1) fail("config key 'sr_window' must be at least 1");
  if (snapshot_every < 0) fail("config key 'snapshot_every' must be >= 0");
  if (checkpoint_every < 0) fail("config key 'checkpoint_every' must be >= 0");
  net.resnet.validate();
}

EnvSpec task_spec(const TrainConfig& cfg) {
  return cfg.task == "3d" ? env_3d_spec(cfg.env3d) : env_2d_spec(cfg.env2d);
}

std::unique_ptr<Env> make_task_env(const TrainConfig& cfg) {
  if (cfg.task == "3d") return std::make_unique<Env3D>(cfg.env3d);
  return std::make_unique<Env2D>(cfg.env2d);
}

}  // namespace relnav
