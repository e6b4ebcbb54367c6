// Flag checks shared by the commands that build a 3D scene (scene3d, env3d,
// record --task 3d), so each names the flag the user typed.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

#include "sim/task3d/scene_3d.h"

namespace relnav::cli {

inline void check_scene3d_flags(const std::string& furniture, int distractors, int width, int height) {
  if (furniture != "random" && furniture != "shelf" && furniture != "cabinet" && furniture != "table")
    throw std::invalid_argument("--furniture: unknown furniture '" + furniture + "' (shelf, cabinet, table or random)");
  if (distractors < 0 || distractors > kMaxDistractors3D)
    throw std::invalid_argument("--distractors must be in [0, " + std::to_string(kMaxDistractors3D) + "], got " +
                                std::to_string(distractors));
  for (auto [flag, v] : {std::pair<const char*, int>{"--width", width}, {"--height", height}})
    if (v < 16 || v > 4096)
      throw std::invalid_argument(std::string(flag) + " must be in [16, 4096], got " + std::to_string(v));
}

}  // namespace relnav::cli
