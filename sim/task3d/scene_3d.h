// The standard 3D relational choice scene, after iGibson's relational object
// search task: two copies of one furniture type left and right ahead of the
// agent, the target object on one in the goal relation, its twin (same
// category) on the other in the other relation, and distractors of other
// categories. Placed, dropped, settled by physics, then verified with the
// relation rules; a scene that fails is resampled.
//
// Frame (docs/task-3d.md, "Conventions"): the agent stands at the origin facing +x, +y is
// its left, +z up. Furniture centres are at (forward_distance, +-lateral_offset),
// turned so that their open fronts face the agent (-x).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/env/env.h"
#include "sim/physics/world_3d.h"
#include "sim/render/world_renderer.h"

namespace relnav {

struct Scene3DConfig {
  std::string furniture = "random";  // shelf | cabinet | table | random (uniform per scene)
  // Target categories and the distractors' pool (a distractor never shares the target's category).
  std::vector<std::string> object_categories{"bowl", "cup", "apple", "box", "bottle", "book", "shoe"};
  float lateral_offset = 1.25f;      // furniture centres at y = +-lateral_offset
  float forward_distance = 1.5f;     // ... and x = forward_distance
  int num_distractors = 4;           // 0 .. kMaxDistractors3D
  float floor_fraction = 0.4f;       // probability that a distractor goes on the floor (else on
                                     // furniture, or the floor when that is full)
  float drop_height = 0.01f;         // objects start this far above their support
  float edge_margin = 0.02f;         // footprints keep this far inside a support's edges
  float object_gap = 0.02f;          // objects start at least this far apart (AABBs)
  float agent_clearance = 0.6f;      // floor objects keep this far from the agent (x-y)
  Vec3f room_size{6.f, 6.f, 2.5f};   // interior, centred on the agent
  int max_attempts = 20;             // resamples before giving up (std::runtime_error)
  int max_placement_tries = 200;     // per object, before the attempt counts as failed
  PhysicsOptions physics;
  SettleOptions settle;

  // The agent's camera (see agent_camera). 110 degrees keeps both furniture
  // copies whole in a square image: a table's outer back corner lies ~56 degrees
  // off the heading (90 degrees cuts the outer halves off). Pitched 25 degrees
  // down, the view spans the floor under a table up to just above a shelf top.
  float camera_height = 1.2f;        // metres above the floor
  float camera_pitch_deg = 25.f;     // downwards
  float hfov_deg = 110.f;            // horizontal field of view
  int width = 128, height = 128;     // image size

  void validate() const;  // std::invalid_argument naming the field
};

inline constexpr int kMaxDistractors3D = 60;

// The catalog at default_catalog_path(), loaded once per process.
std::shared_ptr<const AssetCatalog> shared_default_catalog();

struct Scene3D {
  uint64_t seed = 0;
  int attempts = 0;                      // 1 = the first sample was kept (redraws + 1)
  std::vector<std::string> rejections;   // why each earlier attempt failed
  std::string furniture;                 // asset name of both copies
  Goal goal;                             // relation, target / reference category ids (vocabulary_3d), text
  EdgeType twin_relation = EdgeType::kOnTop;
  bool target_left = true;               // target on the left (+y) copy
  int left_furniture_id = 0, right_furniture_id = 0;
  int target_id = 0, twin_id = 0;
  int target_furniture_id = 0, twin_furniture_id = 0;
  std::vector<int> distractor_ids;
  SettleResult settle;                   // of the kept attempt
  AgentPose3 agent;                      // origin, yaw 0
  Camera camera;                         // agent_camera(agent, config)
  int width = 0, height = 0;             // image size the camera is meant for
  std::unique_ptr<World3D> world;        // settled
};

// Camera at `camera_height` above the agent, looking along its heading and
// pitched down by camera_pitch_deg; near 0.05 m, far 20 m.
Camera agent_camera(const AgentPose3& agent, const Scene3DConfig& cfg);

// The goal text, e.g. "bowl inside shelf", "cup on top of table", "apple under table".
std::string goal_text_3d(const std::string& target, EdgeType relation, const std::string& reference);

// A task's own test of a settled, verified scene: "" keeps it, anything else
// is why it was redrawn.
using SceneCheck3D = std::function<std::string(const Scene3D&)>;

// Samples, settles and verifies scenes from `seed` (and passes them to
// `accept`, when given) until one passes (deterministic: the same seed and
// config give the same scene, attempts included). std::runtime_error after
// cfg.max_attempts failures.
Scene3D generate_scene_3d(const Scene3DConfig& cfg, std::shared_ptr<const AssetCatalog> catalog,
                          uint64_t seed, const SceneCheck3D& accept = {});

// Why `scene` does not read as intended, or "" when it does: the target is
// in the goal relation to its furniture; the twin is in the other relation to
// its own and in the goal relation to no furniture; every object lies in the room.
std::string verify_scene_3d(const Scene3D& scene);

}  // namespace relnav
