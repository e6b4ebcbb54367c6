// What a 3D world holds and where everything starts: plain data that
// simulation never changes (MuJoCo's model), and the builders scenes use.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "graph/geometry.h"
#include "sim/asset/asset_catalog.h"

namespace relnav {

// Rotation by `yaw` radians about +z.
Quat quat_from_yaw(float yaw);
// Exact quarter turns about +z (k * 90 degrees, any integer k).
Quat quat_from_quarter_turns(int k);
// The asset-local box turned by k quarter turns about +z, then moved by `position`.
// Exact (coordinates are swapped and negated, no sin/cos).
Box3 transform_box_quarter(const Box3& local, const Vec3f& position, int quarter_turns);
// The world AABB of an asset's mesh vertices at `pose`, each axis scaled by `scale` first.
Box3 asset_world_aabb(const Asset& asset, const Pose3& pose, const Vec3f& scale = {1, 1, 1});

// One body of a world, as it starts.
struct BodySpec {
  std::string name;           // unique instance name, e.g. "shelf_left", "bowl_target"
  std::string asset;          // catalog asset; its name is the body's category
  Pose3 pose;                 // static bodies: quarter turns about +z only
  Vec3f scale{1, 1, 1};       // > 0; only structures may differ from 1 (walls, floor are unit boxes)
};

// A static body at `position` turned k quarter turns about +z, or an object
// with yaw `yaw` radians (the two helpers scene builders need).
BodySpec body_spec(const std::string& name, const std::string& asset, const Vec3f& position,
                   int quarter_turns = 0);
BodySpec object_spec(const std::string& name, const std::string& asset, const Vec3f& position,
                     float yaw = 0.f);

// A room's interior, floor (z = 0) to ceiling, and the category of its
// graph node: 0, the directed task's one untyped room, or a room type of
// vocabulary_home().
struct RoomSpec {
  Box3 box;
  int category = 0;
};

struct WorldSpec {
  std::vector<RoomSpec> rooms;   // the graph's room nodes, in order; one in a directed scene
  std::vector<BodySpec> bodies;  // body id = index + 1

  // The smallest box around every room (a single room's box).
  Box3 rooms_extent() const;
};

// A room of interior size `size` (x, y, height) centred on `centre` (x, y):
// bodies floor, wall_front (+x), wall_back (-x), wall_left (+y), wall_right (-y),
// ids 1..5, walls `wall_thickness` thick outside the interior.
WorldSpec room_spec(const Vec3f& size, const std::array<float, 2>& centre = {0, 0},
                    float wall_thickness = 0.1f);

}  // namespace relnav
