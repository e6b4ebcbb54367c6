// The 3D world: a room (floor + 4 walls), static furniture and dynamic
// objects from the asset catalog, simulated by Bullet.
//
// MuJoCo style, the description and the state are separate: a WorldSpec says
// what the world holds and where everything starts (plain data, never changed
// by simulation); a World3D is one running simulation of a spec (poses,
// velocities, contacts).
//
//   WorldSpec spec = room_spec({6, 6, 2.5});
//   spec.bodies.push_back(body_spec("shelf_left", "shelf", {1.5f, 1.25f, 0}, -1));
//   spec.bodies.push_back(body_spec("bowl", "bowl", {1.5f, 1.25f, 1.21f}));
//   World3D world(catalog, spec);
//   SettleResult r = world.settle();
//   world.relation(2 /*bowl*/, 1 /*shelf*/);  // kOnTop
//
// Conventions (docs/task-3d.md, "Conventions"): metres, right-handed, +z up, gravity
// -9.81 m/s^2 along z, floor top at z = 0. Body ids are 1..N in spec order
// (0 = nothing, as in the renderer's segmentation). Quaternions are stored
// [x, y, z, w]. Static bodies (furniture, walls, floor) turn about +z by
// multiples of 90 degrees only, so their boxes stay axis-aligned.
//
// Determinism: a fixed time step, no wall clock, Bullet's single-threaded
// sequential-impulse solver and a fresh Bullet world per World3D: the same
// spec and the same calls give bitwise identical poses.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graph/relations_3d.h"
#include "graph/scene_graph.h"
#include "sim/asset/asset_catalog.h"
#include "sim/asset/vocabulary_3d.h"
#include "sim/physics/world_spec.h"

namespace relnav {

struct PhysicsOptions {
  float time_step = 1.f / 240.f;  // seconds per step
  float gravity = 9.81f;          // along -z
  int solver_iterations = 10;
  float object_friction = 0.6f;
  float static_friction = 0.8f;   // furniture, walls, floor
  float rolling_friction = 0.002f;  // objects; stops round ones rolling for ever
  float linear_damping = 0.04f;
  float angular_damping = 0.1f;
  float object_margin = 0.002f;   // collision margin of objects (Bullet's default 4 cm is too coarse)
  float static_margin = 0.004f;
  // Contact points farther apart than this are not reported by contacts().
  float contact_distance = 0.005f;
  void validate() const;  // std::invalid_argument naming the bad field
};

struct SettleOptions {
  float max_linear_speed = 0.01f;   // m/s, every dynamic body
  float max_angular_speed = 0.1f;   // rad/s
  int consecutive_steps = 24;       // below both thresholds this many steps in a row
  int max_steps = 2400;             // give up after this many steps (10 s at 240 Hz)
  void validate() const;
};

struct SettleResult {
  bool settled = false;
  int steps = 0;  // steps taken by this call
};

// A named furniture region in world coordinates.
struct WorldRegion {
  std::string name;
  EdgeType relation = EdgeType::kInside;
  Box3 box;
};

// What a body is: fixed by the spec and the catalog for the world's life
// (MuJoCo's model side).
struct BodyInfo {
  int id = 0;                 // 1..N
  std::string name;           // BodySpec::name
  std::string category;       // asset name
  int category_id = 0;        // in vocabulary_home(); structures: 0 (the room)
  AssetKind kind = AssetKind::kObject;
  // Furniture only, in world coordinates (furniture never moves).
  std::vector<WorldRegion> cavities;  // kInside / kUnder free volumes
  std::vector<WorldRegion> supports;  // kOnTop / kInside flat surfaces
};

// Where a body is now: changes as the simulation steps (MuJoCo's data side).
struct BodyState {
  Pose3 pose;
  Mat4f model = kIdentity4;   // mesh -> world (rotation, translation, scale), for rendering
  Box3 aabb;                  // world AABB of the mesh vertices (tight; no collision margin)
  Vec3f linear_velocity{0, 0, 0};
  Vec3f angular_velocity{0, 0, 0};
};

class World3D {
 public:
  // Builds the Bullet world. std::invalid_argument for an unknown asset, a
  // duplicate name, a non-unit scale on a non-structure, a static body turned
  // other than by quarter turns about +z, or bad options.
  World3D(std::shared_ptr<const AssetCatalog> catalog, WorldSpec spec, PhysicsOptions options = {});
  ~World3D();
  World3D(World3D&&) noexcept;
  World3D& operator=(World3D&&) noexcept;
  World3D(const World3D&) = delete;
  World3D& operator=(const World3D&) = delete;

  const WorldSpec& spec() const;
  const AssetCatalog& catalog() const;
  const PhysicsOptions& options() const;

  int num_bodies() const;
  // std::out_of_range unless 1 <= id <= num_bodies(); index = id - 1 in the vectors.
  const BodyInfo& info(int id) const;
  const std::vector<BodyInfo>& infos() const;
  const BodyState& body(int id) const;
  const std::vector<BodyState>& bodies() const;
  int find(const std::string& name) const;       // body id, 0 when absent

  // Advances `n` fixed time steps.
  void step(int n = 1);
  // Steps until every dynamic body has been slow for options.consecutive_steps
  // steps in a row, or options.max_steps have been taken.
  SettleResult settle(const SettleOptions& options = {});
  int64_t steps_taken() const;
  double sim_time() const;  // steps_taken() * time_step

  // Contact points of the last collision pass (Bullet's persistent manifolds),
  // within options().contact_distance; normal_on_b points from body_b to body_a.
  std::vector<Contact3> contacts() const;

  // The bodies as the relation rules see them: the room (body_id -1), then
  // furniture and objects in id order; walls and floor are left out.
  std::vector<Body3> graph_bodies() const;
  // The full ground-truth scene graph (build_graph_3d) seen from `agent`.
  void build_graph(const AgentPose3& agent, SceneGraph* g) const;
  // The relation of object `object_id` to furniture `furniture_id` by the
  // rules of graph/relations_3d.h; nullopt when none holds.
  std::optional<EdgeType> relation(int object_id, int furniture_id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relnav
