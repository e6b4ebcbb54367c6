// One 3D navigate-and-choose episode played step by step, with every step's
// frames and the episode record written to a folder (docs/file-formats.md, "Episode folders of relnav env3d").
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "sim/task/task_config.h"
#include "sim/task3d/env_3d.h"

namespace relnav::experiments {

struct PlayOptions3D {
  TaskConfig task;  // a validated navigation task
  uint64_t seed = 0;
  std::filesystem::path dir;  // the episode folder: filled under a temporary name, then renamed into place
  bool quit_hint = false;     // the start line mentions "q quit"
  // The action to take in `env` now, or kStopEpisode to end the episode here.
  std::function<int(const Env3D& env)> next_action;
  // Runs after the last step, before anything is committed; throwing from it writes nothing.
  std::function<void()> before_commit;
};

// Prints a line per step and the outcome.
void play_episode_3d(const PlayOptions3D& options);

}  // namespace relnav::experiments
