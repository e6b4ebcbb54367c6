// The task an experiment runs, as one plain config: which task, the settings
// both tasks share, and each task's own. Its keys are the task's share of
// `relnav train`'s config keys (docs/training.md, "Config keys"); the same table serves
// config files, key=value overrides and config.json. The one place that turns
// a task name into an env.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/env/env.h"
#include "sim/task/config_values.h"
#include "sim/task2d/env_2d.h"
#include "sim/task3d/env_3d.h"

namespace relnav {

enum class TaskKind { k2D, k3D };

// "MIN:MAX" or "N", at most kMaxDistractors2D. Throws std::invalid_argument
// "--distractors '...': ..." (the 3D task then takes one count).
void parse_distractor_range(const std::string& spec, int* min, int* max);

const char* task_name(TaskKind kind);  // "2d", "3d"
// Throws std::invalid_argument "config key 'task': unknown task ..." for anything else.
TaskKind parse_task_kind(const std::string& name);

struct TaskConfig {
  TaskKind kind = TaskKind::k2D;
  int width = 128, height = 128;    // image size, either task
  // As given: "MIN:MAX" or "N" (parsed when set). The 3D scene takes one
  // count, so a 3D task refuses a range.
  std::string distractors = "0:0";
  std::string dummy_types = "1";    // 2D: a count or a comma list of names
  // 3D: the rules and the scene; env_3d() sets its image size and distractor
  // count from the fields above.
  Env3DConfig nav3d;

  Env2DConfig env_2d() const;
  Env3DConfig env_3d() const;
  // Throws std::invalid_argument naming the key at fault.
  void validate() const;
  EnvSpec spec() const;
  std::unique_ptr<Env> make_env() const;  // of a validated config
  // This task as evaluation plays it: training aids (the curriculum start,
  // scenes shared by episodes) off.
  TaskConfig for_evaluation() const;
  // What the task is, for the layers above that must not compare kinds.
  bool has_navigation() const;  // EnvSpec::has_navigation
  bool has_depth() const;       // EnvSpec::has_depth
  // How many envs evaluation steps at once: a navigation env holds a physics
  // world and a navigation grid, so fewer.
  int eval_batch_envs() const;
};

// The task keys in their documented order: task, distractors, dummy_types,
// width, height, then the 3D keys.
const std::vector<ConfigKey<TaskConfig>>& task_config_keys();
// Sets one task key from text; throws std::invalid_argument "unknown config
// key 'K' (known: ...)" for a key outside task_config_keys(), or what the
// key's parser throws.
void set_task_config_value(TaskConfig* cfg, const std::string& key, const std::string& value);

}  // namespace relnav
