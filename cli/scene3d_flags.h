// Flag checks shared by the commands that build a 3D scene (scene3d, env3d,
// record --task 3d|explore), so each names the flag the user typed.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim/task/task_config.h"
#include "sim/task3d/home_scene_3d.h"
#include "sim/task3d/scene_3d.h"

namespace relnav::cli {

// `explore`: the distractors spread over a home, with its own bound.
inline void check_scene3d_flags(const std::string& furniture, int distractors, int width, int height,
                                bool explore = false) {
  const int max_distractors = explore ? kMaxDistractorsHome : kMaxDistractors3D;
  if (furniture != "random" && furniture != "shelf" && furniture != "cabinet" && furniture != "table")
    throw std::invalid_argument("--furniture: unknown furniture '" + furniture + "' (shelf, cabinet, table or random)");
  if (distractors < 0 || distractors > max_distractors)
    throw std::invalid_argument("--distractors must be in [0, " + std::to_string(max_distractors) + "], got " +
                                std::to_string(distractors));
  for (auto [flag, v] : {std::pair<const char*, int>{"--width", width}, {"--height", height}})
    if (v < 16 || v > 4096)
      throw std::invalid_argument(std::string(flag) + " must be in [16, 4096], got " + std::to_string(v));
}

// --rooms into `task`; a bad value is refused naming the flag.
inline void set_rooms_flag(TaskConfig* task, const std::string& rooms) {
  try {
    set_task_config_value(task, "rooms", rooms);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--rooms" + std::string(e.what()).substr(std::string("config key 'rooms'").size()));
  }
}

// The validated task of a scene command's flags: --task 3d or explore;
// no distractors is the task's default (3d 4, explore 8); rooms "" is the
// home's default, and only explore takes it.
inline TaskConfig scene_task(const std::string& task_flag, const std::string& furniture,
                             std::optional<int> distractors_flag, const std::string& rooms, int width, int height) {
  TaskConfig task;
  if (task_flag != "3d" && task_flag != "explore")
    throw std::invalid_argument("--task: unknown task '" + task_flag + "' (3d or explore)");
  task.kind = parse_task_kind(task_flag);
  const bool explore = task.kind == TaskKind::kExplore;
  const int distractors = distractors_flag.value_or(explore ? HomeSceneConfig().num_distractors
                                                             : Scene3DConfig().num_distractors);
  check_scene3d_flags(furniture, distractors, width, height, explore);
  if (!rooms.empty()) {
    if (!explore) throw std::invalid_argument("--rooms applies to --task explore only");
    set_rooms_flag(&task, rooms);
  }
  task.nav3d.scene.furniture = furniture;
  task.distractors = std::to_string(distractors);
  task.width = width;
  task.height = height;
  task.validate();
  return task;
}

}  // namespace relnav::cli
