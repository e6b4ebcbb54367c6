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

enum class TaskKind { k2D, k3D, kExplore };

// "MIN:MAX" or "N": the exploratory task's room count, within 2..12. Throws
// std::invalid_argument "config key 'rooms' ...".
void parse_room_range(const std::string& spec, int* min, int* max);

// "MIN:MAX" or "N", at most kMaxDistractors2D. Throws std::invalid_argument
// "--distractors '...': ..." (the 3D task then takes one count).
void parse_distractor_range(const std::string& spec, int* min, int* max);

const char* task_name(TaskKind kind);  // "2d", "3d", "explore"
// Throws std::invalid_argument "config key 'task': unknown task ..." for anything else.
TaskKind parse_task_kind(const std::string& name);

struct TaskConfig {
  TaskKind kind = TaskKind::k2D;
  int width = 128, height = 128;    // image size, either task
  // As given: "MIN:MAX" or "N" (parsed when set). The 3D scene takes one
  // count, so a 3D task refuses a range.
  std::string distractors = "0:0";
  std::string dummy_types = "1";    // 2D: a count or a comma list of names
  // 3D and explore: the step limit; 0 is the task's own (3d 100, explore 500).
  int max_episode_steps = 0;
  // 3D and explore: the rules and the scene (explore: the home too);
  // env_3d() sets its image size, distractor count, step limit and task from
  // the fields above.
  Env3DConfig nav3d;

  Env2DConfig env_2d() const;
  Env3DConfig env_3d() const;
  int episode_step_limit() const;  // max_episode_steps, or the task's own
  std::string rooms_text() const;  // the rooms key's value: "MIN:MAX", or "N"
  // Throws std::invalid_argument naming the key at fault.
  void validate() const;
  EnvSpec spec() const;
  std::unique_ptr<Env> make_env() const;  // of a validated config
  // This task in its benchmark's setting (docs/training.md, "Defaults per
  // task"): 2d as it is; 3d 64 x 64 RGB-D, 4 distractors, 60
  // steps, a cheap wrong choice and the curriculum start; explore the same
  // with 8 distractors and its 500 steps.
  TaskConfig standard_setting() const;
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
// width, height, then the 3D keys, then the exploratory task's.
const std::vector<ConfigKey<TaskConfig>>& task_config_keys();
// False for a task key that a task of `kind` does not read: 2d reads task,
// distractors, dummy_types, width and height; 3d all but dummy_types, rooms
// and doorway_nodes; explore all but dummy_types. True for any other key.
bool task_key_applies(TaskKind kind, const std::string& key);
// Sets one task key from text; throws std::invalid_argument "unknown config
// key 'K' (known: ...)" for a key outside task_config_keys(), or what the
// key's parser throws.
void set_task_config_value(TaskConfig* cfg, const std::string& key, const std::string& value);

}  // namespace relnav
