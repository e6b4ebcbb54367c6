#include "sim/task3d/placement_3d.h"

#include <algorithm>
#include <cmath>

#include "graph/relations_3d.h"

namespace relnav {

namespace {

constexpr double kPi = 3.14159265358979323846;

Box3 offset(const Box3& b, const Vec3f& d) {
  return {{b.min[0] + d[0], b.min[1] + d[1], b.min[2] + d[2]},
          {b.max[0] + d[0], b.max[1] + d[1], b.max[2] + d[2]}};
}

}  // namespace

bool boxes_overlap(const Box3& a, const Box3& b, float gap) {
  for (int k = 0; k < 3; ++k)
    if (a.max[k] + gap <= b.min[k] || b.max[k] + gap <= a.min[k]) return false;
  return true;
}

void add_furniture_slots(const Asset& fa, const Vec3f& pos, int turns, int f, std::vector<Slot>* slots) {
  std::vector<Box3> cavities;
  for (const AssetRegion& c : fa.cavities) {
    const Box3 w = transform_box_quarter(c.box, pos, turns);
    if (c.relation == EdgeType::kInside) cavities.push_back(w);
    if (c.relation == EdgeType::kUnder)  // the floor beneath, up to the underside of the top
      slots->push_back({f, EdgeType::kUnder, {{w.min[0], w.min[1], 0}, {w.max[0], w.max[1], 0}}, w.max[2]});
  }
  for (const AssetRegion& s : fa.supports) {
    const Box3 w = transform_box_quarter(s.box, pos, turns);
    if (s.relation == EdgeType::kOnTop) {
      slots->push_back({f, EdgeType::kOnTop, w, 0.5f});
    } else {
      // A board: the cavity whose floor it is gives the headroom.
      for (const Box3& c : cavities)
        if (std::fabs(c.min[2] - w.max[2]) < 1e-4f && footprint_overlap(w, c) > 0.5f)
          slots->push_back({f, EdgeType::kInside, w, c.max[2] - w.max[2]});
    }
  }
}

bool ObjectPlacer::place(const std::string& category, const std::string& name, const std::vector<const Slot*>& choices,
                         const FloorCheck& floor_blocked, WorldSpec* spec) {
  if (choices.empty()) return false;
  const Asset& a = cat_.at(category);
  const float m = opt_.edge_margin;
  for (int t = 0; t < opt_.max_tries; ++t) {
    const Slot& s = *choices[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(choices.size()) - 1))];
    const float yaw = rng_.uniformf(0.f, static_cast<float>(2 * kPi));
    Pose3 pose;
    pose.orientation = quat_from_yaw(yaw);
    const Box3 local = asset_world_aabb(a, pose);  // about the asset origin
    const Vec3f e = local.size(), c = local.centre();
    if (e[2] + opt_.drop_height + 0.01f > s.headroom) continue;
    const float x0 = s.surface.min[0] + e[0] / 2 + m, x1 = s.surface.max[0] - e[0] / 2 - m;
    const float y0 = s.surface.min[1] + e[1] / 2 + m, y1 = s.surface.max[1] - e[1] / 2 - m;
    if (x0 > x1 || y0 > y1) continue;
    const float cx = rng_.uniformf(x0, x1), cy = rng_.uniformf(y0, y1);
    pose.position = {cx - c[0], cy - c[1], s.surface.max[2] + opt_.drop_height - local.min[2]};
    const Box3 box = offset(local, pose.position);
    if (s.furniture < 0 && floor_blocked && floor_blocked(box, cx, cy, e)) continue;
    bool clash = false;
    for (const Box3& p : placed_) clash |= boxes_overlap(box, p, opt_.object_gap);
    if (clash) continue;
    placed_.push_back(box);
    BodySpec b;
    b.name = name;
    b.asset = category;
    b.pose = pose;
    spec->bodies.push_back(b);
    return true;
  }
  return false;
}

}  // namespace relnav
