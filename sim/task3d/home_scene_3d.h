// The exploratory search scene, after the iGibson project's exploratory
// relational search: a home of several typed rooms (sim/home), furniture set
// against the walls by room type, the target on, in or under one piece in the
// goal's relation, a twin of the same category that differs from the goal in
// its relation, its furniture kind or its room type, distractors across the
// home, and the agent starting in another room than the target's. Placed,
// dropped, settled by physics and verified like the directed scene; rules in
// docs/task-explore.md, "Scenes".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/home/home_layout.h"
#include "sim/task3d/scene_3d.h"

namespace relnav {

struct HomeSceneConfig {
  HomeLayoutConfig layout;
  int num_distractors = 8;           // 0 .. kMaxDistractorsHome, across the home
  float floor_fraction = 0.3f;       // probability that a distractor goes on the floor
  int min_furniture = 2, max_furniture = 3;  // per room (fewer where the room's kinds run out)
  float approach_clearance = 0.6f;   // free floor in front of each piece (x-y, metres)
  float furniture_gap = 0.15f;       // between pieces' footprints
  float door_clearance = 0.7f;       // furniture keeps this far from a doorway
  float start_clearance = 0.5f;      // the start keeps this far from furniture and walls
  void validate() const;             // std::invalid_argument naming the field
};

inline constexpr int kMaxDistractorsHome = 60;

// The furniture kinds a room of type `t` draws from, in order.
const std::vector<std::string>& furniture_for_room(RoomType t);

// A home scene as the 3D env plays it: Scene3D's fields (goal, target, twin,
// their furniture, distractors, agent, camera, world) and the home's own.
struct HomeScene3D {
  Scene3D scene;                  // furniture: the goal's furniture kind
  HomeLayout layout;
  int target_room = 0, twin_room = 0, start_room = 0;  // indices into layout.rooms
  std::string twin_furniture;     // the twin's furniture kind
  std::vector<int> furniture_ids; // every piece, in body order
};

// The goal text, e.g. "bowl inside cabinet in kitchen".
std::string goal_text_home(const std::string& target, EdgeType relation, const std::string& furniture, RoomType room);

using HomeSceneCheck = std::function<std::string(const HomeScene3D&)>;

// Samples, settles and verifies home scenes from `seed` until one passes
// (deterministic). The home itself is drawn once per seed; attempts redraw
// furniture and objects. std::runtime_error after base.max_attempts failures.
HomeScene3D generate_home_scene_3d(const Scene3DConfig& base, const HomeSceneConfig& cfg,
                                   std::shared_ptr<const AssetCatalog> catalog, uint64_t seed,
                                   const HomeSceneCheck& accept = {});

// Why `home` does not read as intended, or "" when it does: the target is in
// the goal relation to its furniture, the twin in its own relation to its
// own, no object of the target's category but the target stands in the goal
// relation to furniture of the goal's kind in a room of the goal's type, every
// object lies in a room, the start is in another room than the target's.
std::string verify_home_scene_3d(const HomeScene3D& home);

}  // namespace relnav
