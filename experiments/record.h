// Episode videos (H.264 in MP4) of a policy playing held-out episodes (the
// seeds evaluation uses). 2D: the agent's view beside the scene graph coloured
// by the policy's node attention, with the goal, action, probability and
// reward. 3D: the RGB view, the depth as a colour map, a top-down map with the
// path so far, and the partial scene graph (attention where the policy has
// it), a frame per step.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "policy/checkpoint.h"
#include "sim/task/task_config.h"

namespace relnav::experiments {

// What to record, checked and resolved (the command line does that).
struct RecordPlan {
  TaskConfig task;               // validated, as evaluation plays it (TaskConfig::for_evaluation)
  LoadedCheckpoint checkpoint;   // its model plays; without one, `policy` does
  std::string policy;            // "random" or "oracle"
  bool sample = false;           // the checkpoint's actions drawn from its policy, as `eval --sample`
  uint64_t seed = 0;             // evaluation seed of the episodes
  int episodes = 4;
  double fps = 10, hold = 1.0;   // hold: seconds each state is shown (3D: the first and last)
  std::filesystem::path out;     // .mp4, written all or nothing
  std::string frames_dir;        // also every frame as a PNG here, when set
};

// Plays, writes the video and prints a line per 3D episode and a summary.
// Throws std::runtime_error for I/O (a missing H.264 encoder included).
void record_video(RecordPlan plan);

}  // namespace relnav::experiments
