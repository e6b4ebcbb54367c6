#include "graph/relations_3d.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace relnav {

namespace {

// Is the contact one where `object` is pushed up by `support`?
bool pushes_up(const Contact3& c, int object, int support) {
  if (c.body_a == object && c.body_b == support) return c.normal_on_b[2] >= kOnTopMinNormalZ;
  if (c.body_a == support && c.body_b == object) return -c.normal_on_b[2] >= kOnTopMinNormalZ;
  return false;
}

}  // namespace

float footprint_overlap(const Box3& a, const Box3& b) {
  const float ax = a.max[0] - a.min[0], ay = a.max[1] - a.min[1];
  const float area = ax * ay;
  if (!(area > 0.f)) {
    const Vec3f c = a.centre();
    const bool in = c[0] >= b.min[0] && c[0] <= b.max[0] && c[1] >= b.min[1] && c[1] <= b.max[1];
    return in ? 1.f : 0.f;
  }
  const float ox = std::min(a.max[0], b.max[0]) - std::max(a.min[0], b.min[0]);
  const float oy = std::min(a.max[1], b.max[1]) - std::max(a.min[1], b.min[1]);
  if (!(ox > 0.f) || !(oy > 0.f)) return 0.f;
  return std::min(1.f, ox * oy / area);
}

bool contact_from_above(const std::vector<Contact3>& contacts, int object_id, int support_id) {
  return std::any_of(contacts.begin(), contacts.end(),
                     [&](const Contact3& c) { return pushes_up(c, object_id, support_id); });
}

bool is_on_top_3d(const Box3& object, bool rests_on_furniture,
                  const std::vector<Box3>& top_surfaces) {
  if (!rests_on_furniture) return false;
  for (const Box3& s : top_surfaces) {
    if (std::fabs(object.min[2] - s.max[2]) > kSupportHeightTol) continue;
    if (footprint_overlap(object, s) >= kMinFootprintOverlap) return true;
  }
  return false;
}

bool is_inside_3d(const Box3& object, const std::vector<Box3>& cavities) {
  for (const Box3& c : cavities) {
    bool in = true;
    for (int k = 0; k < 3 && in; ++k)
      in = object.min[k] >= c.min[k] - kInsideTol && object.max[k] <= c.max[k] + kInsideTol;
    if (in) return true;
  }
  return false;
}

bool is_under_3d(const Box3& object, bool rests_on_furniture,
                 const std::vector<Box3>& under_spaces) {
  if (rests_on_furniture) return false;
  for (const Box3& u : under_spaces) {
    if (object.max[2] > u.max[2] + kUnderTopTol) continue;
    if (footprint_overlap(object, u) >= kMinFootprintOverlap) return true;
  }
  return false;
}

bool is_in_room_3d(const Box3& node, const Box3& room) {
  const Vec3f c = node.centre();
  for (int k = 0; k < 3; ++k)
    if (c[k] < room.min[k] - kRoomTol || c[k] > room.max[k] + kRoomTol) return false;
  return true;
}

bool doorway_joins_room_3d(const Box3& doorway, const Box3& room) {
  for (int k = 0; k < 2; ++k)
    if (doorway.max[k] + kRoomTol < room.min[k] || doorway.min[k] - kRoomTol > room.max[k]) return false;
  return true;
}

std::optional<EdgeType> relation_3d(const Box3& object, bool rests_on_furniture,
                                    const Furniture3& furniture) {
  if (is_inside_3d(object, furniture.cavities)) return EdgeType::kInside;
  if (is_on_top_3d(object, rests_on_furniture, furniture.top_surfaces)) return EdgeType::kOnTop;
  if (is_under_3d(object, rests_on_furniture, furniture.under_spaces)) return EdgeType::kUnder;
  return std::nullopt;
}

void build_graph_3d(const std::vector<Body3>& bodies, const std::vector<Contact3>& contacts,
                    const AgentPose3& agent, SceneGraph* g) {
  g->clear();
  std::vector<size_t> order;  // body index per node
  order.reserve(bodies.size());
  for (BodyKind3 kind : {BodyKind3::kRoom, BodyKind3::kFurniture, BodyKind3::kObject, BodyKind3::kDoorway})
    for (size_t i = 0; i < bodies.size(); ++i)
      if (bodies[i].kind == kind) order.push_back(i);

  // World -> agent frame: translate, then rotate by -yaw about +z.
  const float c = std::cos(agent.yaw), s = std::sin(agent.yaw);
  for (size_t i : order) {
    const Body3& b = bodies[i];
    const Vec3f w = b.box.centre();
    const Vec3f e = b.box.size();
    const float dx = w[0] - agent.position[0], dy = w[1] - agent.position[1];
    Node n;
    n.type = b.kind == BodyKind3::kRoom || b.kind == BodyKind3::kDoorway ? NodeType::kRoom
             : b.kind == BodyKind3::kFurniture                            ? NodeType::kPlane
                                                                          : NodeType::kObject;
    n.category = b.category;
    n.position = {c * dx + s * dy, -s * dx + c * dy, w[2] - agent.position[2]};
    // Extent of the world box along the agent's axes.
    n.size = {std::fabs(c) * e[0] + std::fabs(s) * e[1], std::fabs(s) * e[0] + std::fabs(c) * e[1],
              e[2]};
    n.body_id = b.body_id;
    g->add_node(n);
  }

  const int num_nodes = g->num_nodes();
  for (int r = 0; r < num_nodes && bodies[order[r]].kind == BodyKind3::kRoom; ++r)
    for (int k = 0; k < num_nodes; ++k)
      if ((bodies[order[k]].kind == BodyKind3::kFurniture || bodies[order[k]].kind == BodyKind3::kObject) &&
          is_in_room_3d(bodies[order[k]].box, bodies[order[r]].box))
        g->add_edge(r, k, EdgeType::kContains);

  // (object, support) body ids of every contact from above, for lookup by pair.
  std::vector<std::pair<int, int>> resting;
  for (const Contact3& ct : contacts) {
    if (ct.normal_on_b[2] >= kOnTopMinNormalZ) resting.emplace_back(ct.body_a, ct.body_b);
    if (-ct.normal_on_b[2] >= kOnTopMinNormalZ) resting.emplace_back(ct.body_b, ct.body_a);
  }
  std::sort(resting.begin(), resting.end());

  for (int o = 0; o < num_nodes; ++o) {
    const Body3& obj = bodies[order[o]];
    if (obj.kind != BodyKind3::kObject) continue;
    for (int f = 0; f < num_nodes; ++f) {
      const Body3& fur = bodies[order[f]];
      if (fur.kind != BodyKind3::kFurniture) continue;
      const bool rests = std::binary_search(resting.begin(), resting.end(),
                                            std::make_pair(obj.body_id, fur.body_id));
      if (const auto rel = relation_3d(obj.box, rests, fur.furniture)) g->add_edge(o, f, *rel);
    }
  }

  for (int d = 0; d < num_nodes; ++d) {
    if (bodies[order[d]].kind != BodyKind3::kDoorway) continue;
    for (int r = 0; r < num_nodes && bodies[order[r]].kind == BodyKind3::kRoom; ++r)
      if (doorway_joins_room_3d(bodies[order[d]].box, bodies[order[r]].box)) g->add_edge(r, d, EdgeType::kContains);
  }
}

}  // namespace relnav
