// The geometric rules that turn a 3D scene (boxes and contacts, in world
// metres, +z up) into scene-graph relations, and the 3D scene-graph builder.
// Pure functions: the simulator hands in AABBs and the contact list; nothing
// here knows about Bullet or meshes.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "graph/geometry.h"
#include "graph/scene_graph.h"

namespace relnav {

// One contact point between two bodies. `normal_on_b` is the unit contact
// normal pointing from body b towards body a (Bullet's m_normalWorldOnB), so
// an object a resting on furniture b has normal_on_b close to +z.
struct Contact3 {
  int body_a = -1;
  int body_b = -1;
  Vec3f normal_on_b{0.f, 0.f, 1.f};
};

// Tolerances of the rules (metres unless stated).
// A contact counts as "from above" when its normal, pointing from the
// support into the object, is within ~45 degrees of +z: flat resting gives
// 1.0, an object propped against a board's edge still counts, one leaning on
// a side panel (~0) does not.
inline constexpr float kOnTopMinNormalZ = 0.7f;
// on_top: the object's AABB bottom may lie this far above or below a top
// surface (contact penetration, collision margins, a slightly tilted object).
inline constexpr float kSupportHeightTol = 0.02f;
// on_top / under: at least this fraction of the object's footprint (x-y of
// its AABB) must overlap the surface / under-space footprint, i.e. roughly its
// centre of mass is over it.
inline constexpr float kMinFootprintOverlap = 0.5f;
// inside: the object's AABB may stick out of a cavity by this much on every
// side (resting penetration, an object poking out of an open front).
inline constexpr float kInsideTol = 0.02f;
// under: the object's top may reach this far above the under-space's ceiling
// (the underside of the top), i.e. touching it from below still counts.
inline constexpr float kUnderTopTol = 0.01f;
// Room containment: a node's AABB centre may lie this far outside the room
// box (a body pressed into a wall).
inline constexpr float kRoomTol = 0.05f;

// The relation-relevant parts of one furniture body, in world coordinates.
struct Furniture3 {
  std::vector<Box3> top_surfaces;  // flat boxes objects stand "on top" of
  std::vector<Box3> cavities;      // free volumes objects are "inside"
  std::vector<Box3> under_spaces;  // free volumes objects are "under" (below a table top)
};

// Fraction of a's x-y footprint that overlaps b's, in [0, 1]. A footprint of
// zero area counts as overlapping fully when its centre lies within b's.
float footprint_overlap(const Box3& a, const Box3& b);

// True when some contact between the two bodies pushes `object_id` up, i.e.
// it rests on `support_id` (either order of a and b in the contact).
bool contact_from_above(const std::vector<Contact3>& contacts, int object_id, int support_id);

// on_top: the object rests on the furniture (a contact from above), its AABB
// bottom is within kSupportHeightTol of some top surface's height, and at
// least kMinFootprintOverlap of its footprint lies over that surface.
bool is_on_top_3d(const Box3& object, bool rests_on_furniture,
                  const std::vector<Box3>& top_surfaces);
// inside: the object's AABB lies within some cavity grown by kInsideTol.
bool is_inside_3d(const Box3& object, const std::vector<Box3>& cavities);
// under: the object does not rest on the furniture itself, its top is at most
// kUnderTopTol above some under-space's ceiling, and at least
// kMinFootprintOverlap of its footprint lies within that space's footprint.
bool is_under_3d(const Box3& object, bool rests_on_furniture,
                 const std::vector<Box3>& under_spaces);
// Room containment: the node's AABB centre lies in the room box grown by kRoomTol.
bool is_in_room_3d(const Box3& node, const Box3& room);
// A doorway joins a room when its footprint, grown by kRoomTol, overlaps the
// room's (the opening's sides lie on the two rooms' interiors).
bool doorway_joins_room_3d(const Box3& doorway, const Box3& room);

// The edge from an object to a furniture body, if any. Precedence when
// several rules hold: inside > on_top > under. Inside is the most specific
// (an object on an inner board also rests on the furniture); on_top and
// under exclude each other through the contact condition, under coming last
// so that an object that rests on the furniture is never "under" it.
std::optional<EdgeType> relation_3d(const Box3& object, bool rests_on_furniture,
                                    const Furniture3& furniture);

// kDoorway: an opening between two rooms (the exploratory task's doorway
// nodes); its box spans the wall's thickness, floor to wall top.
enum class BodyKind3 : int { kRoom = 0, kFurniture = 1, kObject = 2, kDoorway = 3 };

struct Body3 {
  BodyKind3 kind = BodyKind3::kObject;
  int category = 0;      // id in the task's vocabulary
  int body_id = -1;      // simulator body, matched against Contact3; rooms may use -1
  Box3 box;              // world AABB (a room: its interior, floor to ceiling)
  Furniture3 furniture;  // kFurniture only
};

// Agent pose: position in world metres, yaw in radians about +z, 0 facing +x.
struct AgentPose3 {
  Vec3f position{};
  float yaw = 0.f;
};

// Builds the scene graph of one 3D observation, like build_graph_2d:
// nodes are the rooms, then the furniture (type plane), then the objects,
// then the doorways (type room), each group in input order. Node position is
// the AABB centre in the agent's frame (x forward, y left, z up, metres);
// size is the AABB's extent along those axes. node.body_id = body_id. Edges:
// every room -> each furniture or object node whose centre is in it
// (`contains`, rooms then nodes in order), then object -> furniture
// relations (objects, then furniture, in order), then every room -> each
// doorway that joins it (`contains`, doorways then rooms in order).
void build_graph_3d(const std::vector<Body3>& bodies, const std::vector<Contact3>& contacts,
                    const AgentPose3& agent, SceneGraph* g);

}  // namespace relnav
