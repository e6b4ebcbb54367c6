// The privileged oracle of the 3D task.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/task3d/env_3d.h"

namespace relnav {

// A privileged oracle that knows the target, to check that the task is solvable
// and that SPL is sane; not a policy. At an episode's first step it renders the
// view of the target from a lattice of poses in the choose region (facing the
// target, every 0.2 m), picks the viewpoint nearest the start (geodesically)
// that shows the target well (>= 2x the visibility threshold, else >= 1x, else
// the best one), then descends the geodesic field to it: of the 360 / turn_deg
// headings it moves along the one that gains most, turning towards it first.
// There it turns to face the target and chooses.
class Oracle3D {
 public:
  int act(const Env3D& env);

 private:
  void plan(const Env3D& env);

  uint64_t seed_ = 0;
  int next_step_ = -1;  // env.episode_steps() expected at the next call; else replan
  std::vector<float> field_;  // geodesic distance to the viewpoint
};

}  // namespace relnav
