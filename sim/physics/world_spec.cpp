#include "sim/physics/world_spec.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/physics/pose_math.h"

namespace relnav {

using namespace pose_math;

Quat quat_from_yaw(float yaw) {
  return {0, 0, static_cast<float>(std::sin(0.5 * yaw)), static_cast<float>(std::cos(0.5 * yaw))};
}

Quat quat_from_quarter_turns(int k) {
  static const float h = static_cast<float>(std::sqrt(0.5));
  switch (((k % 4) + 4) % 4) {
    case 0: return {0, 0, 0, 1};
    case 1: return {0, 0, h, h};
    case 2: return {0, 0, 1, 0};
    default: return {0, 0, -h, h};
  }
}

Box3 transform_box_quarter(const Box3& local, const Vec3f& position, int quarter_turns) {
  return quarter_box(scaled_box(local, {1, 1, 1}), position, quarter_turns);
}

Box3 asset_world_aabb(const Asset& asset, const Pose3& pose, const Vec3f& scale) {
  const Mat3f r = rotation_of(pose.orientation);
  Box3 b = empty_box();
  for (const MeshPart& part : asset.mesh.parts)
    for (const Vec3f& v : part.positions) {
      const Vec3f w = apply(r, {v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]});
      grow(&b, {w[0] + pose.position[0], w[1] + pose.position[1], w[2] + pose.position[2]});
    }
  return b;
}

BodySpec body_spec(const std::string& name, const std::string& asset, const Vec3f& position,
                   int quarter_turns) {
  BodySpec b;
  b.name = name;
  b.asset = asset;
  b.pose.position = position;
  b.pose.orientation = quat_from_quarter_turns(quarter_turns);
  return b;
}

BodySpec object_spec(const std::string& name, const std::string& asset, const Vec3f& position,
                     float yaw) {
  BodySpec b;
  b.name = name;
  b.asset = asset;
  b.pose.position = position;
  b.pose.orientation = quat_from_yaw(yaw);
  return b;
}

Box3 WorldSpec::rooms_extent() const {
  if (rooms.empty()) return {};
  Box3 e = rooms.front().box;
  for (const RoomSpec& r : rooms)
    for (int k = 0; k < 3; ++k) {
      e.min[k] = std::min(e.min[k], r.box.min[k]);
      e.max[k] = std::max(e.max[k], r.box.max[k]);
    }
  return e;
}

WorldSpec room_spec(const Vec3f& size, const std::array<float, 2>& centre, float wall_thickness) {
  if (!(size[0] > 0 && size[1] > 0 && size[2] > 0))
    throw std::invalid_argument("room_spec: room size must be positive");
  if (!(wall_thickness > 0)) throw std::invalid_argument("room_spec: wall_thickness must be positive");
  const float sx = size[0], sy = size[1], h = size[2], t = wall_thickness;
  const float cx = centre[0], cy = centre[1];
  WorldSpec w;
  w.rooms = {{{{cx - sx / 2, cy - sy / 2, 0}, {cx + sx / 2, cy + sy / 2, h}}, 0}};
  // The floor asset's top face is at z = 0; it reaches under the walls.
  BodySpec floor = body_spec("floor", "floor", {cx, cy, 0});
  floor.scale = {sx + 2 * t, sy + 2 * t, t};
  // The x walls span the full outer width, the y walls fit between them.
  BodySpec front = body_spec("wall_front", "wall", {cx + sx / 2 + t / 2, cy, 0});
  front.scale = {t, sy + 2 * t, h};
  BodySpec back = body_spec("wall_back", "wall", {cx - sx / 2 - t / 2, cy, 0});
  back.scale = front.scale;
  BodySpec left = body_spec("wall_left", "wall", {cx, cy + sy / 2 + t / 2, 0});
  left.scale = {sx, t, h};
  BodySpec right = body_spec("wall_right", "wall", {cx, cy - sy / 2 - t / 2, 0});
  right.scale = left.scale;
  w.bodies = {floor, front, back, left, right};
  return w;
}

}  // namespace relnav
