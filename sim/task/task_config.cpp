#include "sim/task/task_config.h"

#include <algorithm>
#include <set>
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

// "MIN:MAX" or "N" as two longs; false for anything else.
bool parse_long_range(const std::string& spec, long* lo, long* hi) {
  const size_t colon = spec.find(':');
  return colon == std::string::npos
             ? parse_long(spec, lo) && (*hi = *lo, true)
             : parse_long(spec.substr(0, colon), lo) && parse_long(spec.substr(colon + 1), hi);
}

}  // namespace

void parse_room_range(const std::string& spec, int* min, int* max) {
  long lo = 0, hi = 0;
  const std::string what = "config key 'rooms': '" + spec + "'";
  if (!parse_long_range(spec, &lo, &hi)) throw std::invalid_argument(what + ": expected MIN:MAX or N");
  if (lo > hi) throw std::invalid_argument(what + ": MIN > MAX");
  if (lo < kMinRooms || hi > kMaxRooms)
    throw std::invalid_argument(what + ": a home has " + std::to_string(kMinRooms) + " to " +
                                std::to_string(kMaxRooms) + " rooms");
  *min = static_cast<int>(lo);
  *max = static_cast<int>(hi);
}

void parse_distractor_range(const std::string& spec, int* min, int* max) {
  long lo = 0, hi = 0;
  if (!parse_long_range(spec, &lo, &hi)) throw std::invalid_argument("--distractors '" + spec + "': expected MIN:MAX or N");
  if (lo < 0 || hi < 0)
    throw std::invalid_argument("--distractors '" + spec + "': counts must not be negative");
  if (lo > hi) throw std::invalid_argument("--distractors '" + spec + "': MIN > MAX");
  if (hi > kMaxDistractors2D)
    throw std::invalid_argument("--distractors '" + spec + "': at most " +
                                std::to_string(kMaxDistractors2D));
  *min = static_cast<int>(lo);
  *max = static_cast<int>(hi);
}

const char* task_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::k3D: return "3d";
    case TaskKind::kExplore: return "explore";
    default: return "2d";
  }
}

TaskKind parse_task_kind(const std::string& name) {
  for (TaskKind k : {TaskKind::k2D, TaskKind::k3D, TaskKind::kExplore})
    if (name == task_name(k)) return k;
  throw std::invalid_argument("config key 'task': unknown task '" + name + "' (known: 2d, 3d, explore)");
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
  int lo = 0, count = 0;
  parse_distractor_range(distractors, &lo, &count);
  c.explore = kind == TaskKind::kExplore;
  (c.explore ? c.home.num_distractors : c.scene.num_distractors) = count;
  c.scene.width = width;
  c.scene.height = height;
  c.max_episode_steps = episode_step_limit();
  return c;
}

std::string TaskConfig::rooms_text() const {
  const HomeLayoutConfig& l = nav3d.home.layout;
  return l.min_rooms == l.max_rooms ? std::to_string(l.min_rooms)
                                    : std::to_string(l.min_rooms) + ":" + std::to_string(l.max_rooms);
}

int TaskConfig::episode_step_limit() const {
  if (max_episode_steps > 0) return max_episode_steps;
  return kind == TaskKind::kExplore ? 500 : 100;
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
  if (kind == TaskKind::kExplore && nav3d.scene.furniture != "random")
    throw std::invalid_argument("config key 'furniture': the explore task furnishes each room by its type ('" +
                                nav3d.scene.furniture + "' given; leave it at random)");
  int lo = 0, hi = 0;
  parse_distractor_range(distractors, &lo, &hi);
  if (lo != hi)
    throw std::invalid_argument(std::string("config key 'distractors': the ") + task_name(kind) +
                                " task takes one count, not the range '" + distractors + "'");
  try {
    env_3d().validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("task ") + task_name(kind) + ": " + e.what());
  }
}

EnvSpec TaskConfig::spec() const { return has_navigation() ? env_3d_spec(env_3d()) : env_2d_spec(env_2d()); }

std::unique_ptr<Env> TaskConfig::make_env() const {
  if (has_navigation()) return std::make_unique<Env3D>(env_3d());
  return std::make_unique<Env2D>(env_2d());
}

TaskConfig TaskConfig::standard_setting() const {
  TaskConfig c = *this;
  if (!has_navigation()) return c;
  c.width = c.height = 64;
  c.distractors = kind == TaskKind::kExplore ? "8" : "4";
  c.max_episode_steps = kind == TaskKind::kExplore ? 0 : 60;
  c.nav3d.failure_penalty = 1;
  c.nav3d.timeout_penalty = 1;
  c.nav3d.curriculum_start_prob = 0.5f;
  c.nav3d.curriculum_start_distance = 0.5f;
  return c;
}

TaskConfig TaskConfig::for_evaluation() const {
  TaskConfig c = *this;
  c.nav3d.curriculum_start_prob = 0;
  c.nav3d.curriculum_far_prob = 0;
  c.nav3d.episodes_per_scene = 1;
  return c;
}

bool TaskConfig::has_navigation() const { return kind != TaskKind::k2D; }
bool TaskConfig::has_depth() const { return kind != TaskKind::k2D; }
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
      {"max_episode_steps",
       [](TaskConfig& c, const std::string& k, const std::string& v) {
         const int n = parse_value<int>(k, v);
         if (n < 1) throw std::invalid_argument(config_key_text(k) + ": must be at least 1, got " + v);
         c.max_episode_steps = n;
       },
       [](const TaskConfig& c) { return json(c.episode_step_limit()); }},
      scalar_key<TaskConfig>("success_reward", RELNAV_MEMBER(nav3d.success_reward)),
      scalar_key<TaskConfig>("failure_penalty", RELNAV_MEMBER(nav3d.failure_penalty)),
      scalar_key<TaskConfig>("time_penalty", RELNAV_MEMBER(nav3d.time_penalty)),
      scalar_key<TaskConfig>("timeout_penalty", RELNAV_MEMBER(nav3d.timeout_penalty)),
      scalar_key<TaskConfig>("shaping_scale", RELNAV_MEMBER(nav3d.shaping_scale)),
      scalar_key<TaskConfig>("curriculum_start_prob", RELNAV_MEMBER(nav3d.curriculum_start_prob)),
      scalar_key<TaskConfig>("curriculum_start_distance", RELNAV_MEMBER(nav3d.curriculum_start_distance)),
      scalar_key<TaskConfig>("curriculum_far_prob", RELNAV_MEMBER(nav3d.curriculum_far_prob)),
      scalar_key<TaskConfig>("curriculum_far_distance", RELNAV_MEMBER(nav3d.curriculum_far_distance)),
      scalar_key<TaskConfig>("room_reward", RELNAV_MEMBER(nav3d.room_reward)),
      scalar_key<TaskConfig>("episodes_per_scene", RELNAV_MEMBER(nav3d.episodes_per_scene)),
      scalar_key<TaskConfig>("premap", RELNAV_MEMBER(nav3d.premap)),
      scalar_key<TaskConfig>("doorway_nodes", RELNAV_MEMBER(nav3d.doorway_nodes)),
      {"rooms",
       [](TaskConfig& c, const std::string&, const std::string& v) {
         parse_room_range(v, &c.nav3d.home.layout.min_rooms, &c.nav3d.home.layout.max_rooms);
       },
       [](const TaskConfig& c) { return json(c.rooms_text()); }},
  };
  return kKeys;
}

bool task_key_applies(TaskKind kind, const std::string& key) {
  if (key == "dummy_types") return kind == TaskKind::k2D;
  if (kind == TaskKind::kExplore) return true;
  if (kind == TaskKind::k3D) return key != "rooms" && key != "doorway_nodes";
  static const std::set<std::string> kShared = {"task", "distractors", "width", "height"};
  if (kShared.count(key)) return true;
  const auto& keys = task_config_keys();
  return std::none_of(keys.begin(), keys.end(), [&key](const ConfigKey<TaskConfig>& k) { return key == k.key; });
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
