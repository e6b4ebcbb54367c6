// The privileged oracle of the 3D task.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/task3d/env_3d.h"

namespace relnav {

// A privileged oracle that knows the target, to check that the task is solvable
// and that SPL is sane; not a policy. It walks to the episode's witness
// (Env3D::witness: the viewpoint nearest the start that shows the target well)
// down the geodesic field: of the 360 / turn_deg headings it moves along the
// one that gains most, turning towards it first. There it takes the shortest
// sequence of at most ten moves and turns (breadth first, by the env's own
// move model, rendering the poses that face the target) to a pose where
// choose picks the target, usually the turns that face it, and chooses.
class Oracle3D {
 public:
  int act(const Env3D& env);

 private:
  void plan(const Env3D& env);
  bool search(const Env3D& env);  // fills script_; false when nothing within reach works

  uint64_t seed_ = 0;
  int next_step_ = -1;  // env.episode_steps() expected at the next call; else replan
  std::vector<float> field_;  // geodesic distance to the viewpoint
  std::vector<int> script_;   // the searched actions still to take
};

}  // namespace relnav
