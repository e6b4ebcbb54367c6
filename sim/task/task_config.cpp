#include "sim/task/task_config.h"

#include <stdexcept>

namespace relnav {

using nlohmann::json;

namespace {

// The whole text as a long, nothing else ("+5", " 5" and "5x" are not).
bool parse_long(const std::string& s, long* out) {
  try {
    *out = parse_number<long>("", s);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

void parse_distractor_range(const std::string& spec, int* min, int* max) {
  const size_t colon = spec.find(':');
  long lo = 0, hi = 0;
  const bool ok = colon == std::string::npos
                      ? parse_long(spec, &lo) && (hi = lo, true)
                      : parse_long(spec.substr(0, colon), &lo) && parse_long(spec.substr(colon + 1), &hi);
  if (!ok) throw std::invalid_argument("--distractors '" + spec + "': expected MIN:MAX or N");
  if (lo < 0 || hi < 0)
    throw std::invalid_argument("--distractors '" + spec + "': counts must not be negative");
  if (lo > hi) throw std::invalid_argument("--distractors '" + spec + "': MIN > MAX");
  if (hi > kMaxDistractors2D)
    throw std::invalid_argument("--distractors '" + spec + "': at most " +
                                std::to_string(kMaxDistractors2D));
  *min = static_cast<int>(lo);
  *max = static_cast<int>(hi);
}

const char* task_name(TaskKind kind) { return kind == TaskKind::k3D ? "3d" : "2d"; }

TaskKind parse_task_kind(const std::string& name) {
  if (name == "2d") return TaskKind::k2D;
  if (name == "3d") return TaskKind::k3D;
  throw std::invalid_argument("config key 'task': unknown task '" + name + "' (known: 2d, 3d)");
}

Env2DConfig TaskConfig::env_2d() const {
  Env2DConfig c;
  c.width = width;
  c.height = height;
  parse_distractor_range(distractors, &c.min_distractors, &c.max_distractors);
  c.dummy_types = parse_dummy_types(dummy_types);
  return c;
}

Env3DConfig TaskConfig::env_3d() const {
  Env3DConfig c = nav3d;
  int lo = 0;
  parse_distractor_range(distractors, &lo, &c.scene.num_distractors);
  c.scene.width = width;
  c.scene.height = height;
  return c;
}

void TaskConfig::validate() const {
  if (kind == TaskKind::k2D) {
    env_2d().validate();
    // The 3d keys too: a 2d config naming an unknown furniture or a
    // non-finite reward is an error, not a value silently ignored.
    try {
      nav3d.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("a 3d key: ") + e.what());
    }
    return;
  }
  int lo = 0, hi = 0;
  parse_distractor_range(distractors, &lo, &hi);
  if (lo != hi)
    throw std::invalid_argument("config key 'distractors': the 3d task takes one count, not the range '" +
                                distractors + "'");
  try {
    env_3d().validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("task 3d: ") + e.what());
  }
}

EnvSpec TaskConfig::spec() const { return kind == TaskKind::k3D ? env_3d_spec(env_3d()) : env_2d_spec(env_2d()); }

std::unique_ptr<Env> TaskConfig::make_env() const {
  if (kind == TaskKind::k3D) return std::make_unique<Env3D>(env_3d());
  return std::make_unique<Env2D>(env_2d());
}

TaskConfig TaskConfig::for_evaluation() const {
  TaskConfig c = *this;
  c.nav3d.curriculum_start_prob = 0;
  c.nav3d.episodes_per_scene = 1;
  return c;
}

bool TaskConfig::has_navigation() const { return kind == TaskKind::k3D; }
bool TaskConfig::has_depth() const { return kind == TaskKind::k3D; }
int TaskConfig::eval_batch_envs() const { return has_navigation() ? 16 : 64; }

const std::vector<ConfigKey<TaskConfig>>& task_config_keys() {
  using Key = ConfigKey<TaskConfig>;
  static const std::vector<Key> kKeys = {
      {"task", [](TaskConfig& c, const std::string&, const std::string& v) { c.kind = parse_task_kind(v); },
       [](const TaskConfig& c) { return json(task_name(c.kind)); }},
      {"distractors",
       [](TaskConfig& c, const std::string&, const std::string& v) {
         int lo = 0, hi = 0;
         parse_distractor_range(v, &lo, &hi);
         c.distractors = v;
       },
       [](const TaskConfig& c) { return json(c.distractors); }},
      {"dummy_types",
       [](TaskConfig& c, const std::string&, const std::string& v) {
         parse_dummy_types(v);
         c.dummy_types = v;
       },
       [](const TaskConfig& c) { return json(c.dummy_types); }},
      scalar_key<TaskConfig>("width", RELNAV_MEMBER(width)),
      scalar_key<TaskConfig>("height", RELNAV_MEMBER(height)),
      {"furniture", [](TaskConfig& c, const std::string&, const std::string& v) { c.nav3d.scene.furniture = v; },
       [](const TaskConfig& c) { return json(c.nav3d.scene.furniture); }},
      scalar_key<TaskConfig>("hfov", RELNAV_MEMBER(nav3d.scene.hfov_deg)),
      scalar_key<TaskConfig>("max_episode_steps", RELNAV_MEMBER(nav3d.max_episode_steps)),
      scalar_key<TaskConfig>("success_reward", RELNAV_MEMBER(nav3d.success_reward)),
      scalar_key<TaskConfig>("failure_penalty", RELNAV_MEMBER(nav3d.failure_penalty)),
      scalar_key<TaskConfig>("time_penalty", RELNAV_MEMBER(nav3d.time_penalty)),
      scalar_key<TaskConfig>("timeout_penalty", RELNAV_MEMBER(nav3d.timeout_penalty)),
      scalar_key<TaskConfig>("shaping_scale", RELNAV_MEMBER(nav3d.shaping_scale)),
      scalar_key<TaskConfig>("curriculum_start_prob", RELNAV_MEMBER(nav3d.curriculum_start_prob)),
      scalar_key<TaskConfig>("curriculum_start_distance", RELNAV_MEMBER(nav3d.curriculum_start_distance)),
      scalar_key<TaskConfig>("episodes_per_scene", RELNAV_MEMBER(nav3d.episodes_per_scene)),
  };
  return kKeys;
}

void set_task_config_value(TaskConfig* cfg, const std::string& key, const std::string& value) {
  if (key.find('\0') != std::string::npos || value.find('\0') != std::string::npos)
    throw std::invalid_argument(config_key_text(key) + ": a NUL character in the key or its value");
  std::string known;
  for (const auto& k : task_config_keys()) {
    if (key == k.key) {
      k.set(*cfg, key, value);
      return;
    }
    known += (known.empty() ? "" : ", ") + std::string(k.key);
  }
  throw std::invalid_argument("unknown config key '" + key + "' (known: " + known + ")");
}

}  // namespace relnav
