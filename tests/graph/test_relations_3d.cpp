#include "graph/relations_3d.h"

#include <gtest/gtest.h>

#include <cmath>

namespace relnav {
namespace {

// Just inside / just beyond a tolerance.
constexpr float kEps = 0.001f;

Box3 box(float x0, float y0, float z0, float x1, float y1, float z1) {
  return {{x0, y0, z0}, {x1, y1, z1}};
}
// A 10 cm cube standing with its bottom-left-front corner at (x, y, z).
Box3 cube_at(float x, float y, float z, float s = 0.1f) {
  return box(x, y, z, x + s, y + s, z + s);
}

// A table as the catalog describes it, placed at the world origin.
Furniture3 table() {
  Furniture3 f;
  f.top_surfaces = {box(-0.5f, -0.3f, 0.72f, 0.5f, 0.3f, 0.72f)};
  f.under_spaces = {box(-0.42f, -0.27f, 0.f, 0.42f, 0.27f, 0.69f)};
  return f;
}

// One shelf level as a cavity, and the shelf's top.
Furniture3 shelf() {
  Furniture3 f;
  f.cavities = {box(-0.38f, -0.175f, 0.02f, 0.38f, 0.165f, 0.40f)};
  f.top_surfaces = {box(-0.4f, -0.175f, 1.2f, 0.4f, 0.175f, 1.2f)};
  return f;
}

Vec3f tilted_normal(float nz) { return {std::sqrt(1.f - nz * nz), 0.f, nz}; }

TEST(FootprintOverlap, FullHalfNoneAndPoint) {
  const Box3 s = box(0, 0, 0, 1, 1, 0);
  EXPECT_FLOAT_EQ(footprint_overlap(cube_at(0.2f, 0.2f, 0), s), 1.f);
  EXPECT_NEAR(footprint_overlap(cube_at(0.95f, 0.2f, 0), s), 0.5f, 1e-4f);
  EXPECT_FLOAT_EQ(footprint_overlap(cube_at(1.0f, 0.2f, 0), s), 0.f);  // touching edges
  EXPECT_FLOAT_EQ(footprint_overlap(box(0.5f, 0.5f, 0, 0.5f, 0.5f, 1), s), 1.f);
  EXPECT_FLOAT_EQ(footprint_overlap(box(1.5f, 0.5f, 0, 1.5f, 0.5f, 1), s), 0.f);
}

TEST(ContactFromAbove, EitherOrderAndOnlyThatPair) {
  const std::vector<Contact3> up = {{7, 3, {0, 0, 1}}};
  EXPECT_TRUE(contact_from_above(up, 7, 3));
  EXPECT_FALSE(contact_from_above(up, 3, 7));  // 3 is pushed down, not up
  EXPECT_FALSE(contact_from_above(up, 7, 4));
  const std::vector<Contact3> swapped = {{3, 7, {0, 0, -1}}};
  EXPECT_TRUE(contact_from_above(swapped, 7, 3));
  EXPECT_FALSE(contact_from_above({}, 7, 3));
}

TEST(ContactFromAbove, NormalToleranceAndSideContacts) {
  EXPECT_TRUE(contact_from_above({{7, 3, tilted_normal(kOnTopMinNormalZ + 0.01f)}}, 7, 3));
  EXPECT_FALSE(contact_from_above({{7, 3, tilted_normal(kOnTopMinNormalZ - 0.01f)}}, 7, 3));
  EXPECT_FALSE(contact_from_above({{7, 3, {1, 0, 0}}}, 7, 3));   // leaning on a side panel
  EXPECT_FALSE(contact_from_above({{7, 3, {0, 0, -1}}}, 7, 3));  // touching from below
}

TEST(OnTop3D, RestingOnTheTopSurface) {
  EXPECT_TRUE(is_on_top_3d(cube_at(0, 0, 0.72f), true, table().top_surfaces));
  // Geometry alone is not enough: no contact from above, no on_top.
  EXPECT_FALSE(is_on_top_3d(cube_at(0, 0, 0.72f), false, table().top_surfaces));
  EXPECT_FALSE(is_on_top_3d(cube_at(0, 0, 0.72f), true, {}));
}

TEST(OnTop3D, HeightToleranceAboveAndBelowTheSurface) {
  const auto& tops = table().top_surfaces;
  EXPECT_TRUE(is_on_top_3d(cube_at(0, 0, 0.72f + kSupportHeightTol - kEps), true, tops));
  EXPECT_FALSE(is_on_top_3d(cube_at(0, 0, 0.72f + kSupportHeightTol + kEps), true, tops));
  EXPECT_TRUE(is_on_top_3d(cube_at(0, 0, 0.72f - kSupportHeightTol + kEps), true, tops));
  EXPECT_FALSE(is_on_top_3d(cube_at(0, 0, 0.72f - kSupportHeightTol - kEps), true, tops));
}

TEST(OnTop3D, FootprintOverlapTolerance) {
  const auto& tops = table().top_surfaces;
  // The table top ends at x = 0.5; a 10 cm cube hangs over the edge.
  const float in = kMinFootprintOverlap * 0.1f + 0.01f * 0.1f;   // 51 % over the top
  const float out = kMinFootprintOverlap * 0.1f - 0.01f * 0.1f;  // 49 %
  EXPECT_TRUE(is_on_top_3d(cube_at(0.5f - in, 0, 0.72f), true, tops));
  EXPECT_FALSE(is_on_top_3d(cube_at(0.5f - out, 0, 0.72f), true, tops));
}

TEST(Inside3D, WithinTheCavity) {
  EXPECT_TRUE(is_inside_3d(cube_at(0, 0, 0.02f), shelf().cavities));
  EXPECT_FALSE(is_inside_3d(cube_at(0, 0, 0.45f), shelf().cavities));  // next level up
  EXPECT_FALSE(is_inside_3d(cube_at(0, 0, 0.02f), {}));
}

TEST(Inside3D, ToleranceOnEveryFace) {
  const Box3 cav = shelf().cavities[0];
  const Box3 obj = cube_at(0, 0, 0.1f);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // Move the cube so that it sticks out of face (axis, side) by `d`.
      auto poking = [&](float d) {
        Box3 b = obj;
        const float shift =
            side == 0 ? (cav.min[axis] - d) - obj.min[axis] : (cav.max[axis] + d) - obj.max[axis];
        b.min[axis] += shift;
        b.max[axis] += shift;
        return b;
      };
      SCOPED_TRACE("axis " + std::to_string(axis) + " side " + std::to_string(side));
      EXPECT_TRUE(is_inside_3d(poking(0.f), {cav}));
      EXPECT_TRUE(is_inside_3d(poking(kInsideTol - kEps), {cav}));
      EXPECT_FALSE(is_inside_3d(poking(kInsideTol + kEps), {cav}));
    }
  }
}

TEST(Inside3D, TooLargeForTheCavity) {
  const Box3 cav = shelf().cavities[0];
  const float h = cav.max[2] - cav.min[2];
  EXPECT_FALSE(is_inside_3d(
      box(0, 0, cav.min[2], 0.1f, 0.1f, cav.min[2] + h + 2 * kInsideTol + kEps), {cav}));
}

TEST(Under3D, OnTheFloorBelowTheTop) {
  EXPECT_TRUE(is_under_3d(cube_at(0, 0, 0), false, table().under_spaces));
  // Resting on the table itself (e.g. on a leg's foot) is not under it.
  EXPECT_FALSE(is_under_3d(cube_at(0, 0, 0), true, table().under_spaces));
  // Beside the table.
  EXPECT_FALSE(is_under_3d(cube_at(0.6f, 0, 0), false, table().under_spaces));
  EXPECT_FALSE(is_under_3d(cube_at(0, 0, 0), false, {}));
}

TEST(Under3D, TopToleranceBelowTheUnderside) {
  const auto& u = table().under_spaces;
  const float underside = 0.69f;
  EXPECT_TRUE(is_under_3d(box(0, 0, 0, 0.1f, 0.1f, underside), false, u));
  EXPECT_TRUE(is_under_3d(box(0, 0, 0, 0.1f, 0.1f, underside + kUnderTopTol - kEps), false, u));
  EXPECT_FALSE(is_under_3d(box(0, 0, 0, 0.1f, 0.1f, underside + kUnderTopTol + kEps), false, u));
}

TEST(Under3D, FootprintOverlapTolerance) {
  const auto& u = table().under_spaces;  // ends at x = 0.42
  const float in = (kMinFootprintOverlap + 0.01f) * 0.1f;
  const float out = (kMinFootprintOverlap - 0.01f) * 0.1f;
  EXPECT_TRUE(is_under_3d(cube_at(0.42f - in, 0, 0), false, u));
  EXPECT_FALSE(is_under_3d(cube_at(0.42f - out, 0, 0), false, u));
}

TEST(Room3D, CentreWithinTheRoomBox) {
  const Box3 room = box(0, 0, 0, 4, 3, 2.5f);
  EXPECT_TRUE(is_in_room_3d(cube_at(1, 1, 0), room));
  EXPECT_TRUE(is_in_room_3d(box(3.5f, 1, 0, 4.4f, 1.1f, 0.1f), room));   // straddles, centre in
  EXPECT_FALSE(is_in_room_3d(box(3.7f, 1, 0, 4.5f, 1.1f, 0.1f), room));  // centre out
  EXPECT_TRUE(is_in_room_3d(box(4 + kRoomTol - kEps, 1, 1, 4 + kRoomTol - kEps, 1, 1), room));
  EXPECT_FALSE(is_in_room_3d(box(4 + kRoomTol + kEps, 1, 1, 4 + kRoomTol + kEps, 1, 1), room));
  EXPECT_TRUE(is_in_room_3d(box(1, 1, -kRoomTol + kEps, 1, 1, -kRoomTol + kEps), room));
  EXPECT_FALSE(is_in_room_3d(box(1, 1, -kRoomTol - kEps, 1, 1, -kRoomTol - kEps), room));
}

TEST(Relation3D, EachRuleOnItsOwn) {
  EXPECT_EQ(relation_3d(cube_at(0, 0, 0.72f), true, table()), EdgeType::kOnTop);
  EXPECT_EQ(relation_3d(cube_at(0, 0, 0), false, table()), EdgeType::kUnder);
  EXPECT_EQ(relation_3d(cube_at(0, 0, 0.02f), true, shelf()), EdgeType::kInside);
  EXPECT_EQ(relation_3d(cube_at(0, 0, 1.2f), true, shelf()), EdgeType::kOnTop);
  EXPECT_EQ(relation_3d(cube_at(2, 0, 0), false, table()), std::nullopt);
  EXPECT_EQ(relation_3d(cube_at(0, 0, 0.72f), false, table()), std::nullopt);  // hovering
}

TEST(Relation3D, PrecedenceInsideThenOnTopThenUnder) {
  // A cavity whose floor is also a top surface and which lies in an
  // under-space: every rule could fire for the same cube.
  Furniture3 f;
  f.cavities = {box(-1, -1, 0, 1, 1, 1)};
  f.top_surfaces = {box(-1, -1, 0, 1, 1, 0)};
  f.under_spaces = {box(-1, -1, 0, 1, 1, 1)};
  const Box3 obj = cube_at(0, 0, 0);
  EXPECT_EQ(relation_3d(obj, true, f), EdgeType::kInside);
  EXPECT_EQ(relation_3d(obj, false, f), EdgeType::kInside);
  f.cavities.clear();
  EXPECT_EQ(relation_3d(obj, true, f), EdgeType::kOnTop);
  EXPECT_EQ(relation_3d(obj, false, f), EdgeType::kUnder);  // not resting: not on_top
  f.top_surfaces.clear();
  EXPECT_EQ(relation_3d(obj, true, f), std::nullopt);  // resting on it: never under
}

// A room, a table and a shelf, and four objects: apple on the table, book
// under it, cup inside the shelf, shoe on the floor in the open.
struct Scene {
  std::vector<Body3> bodies;
  std::vector<Contact3> contacts;
  enum Id {
    kRoomId = 0,
    kTableId = 10,
    kShelfId = 11,
    kApple = 20,
    kBook = 21,
    kCup = 22,
    kShoe = 23
  };
  Scene() {
    Body3 room{BodyKind3::kRoom, 0, kRoomId, box(-3, -3, 0, 3, 3, 2.5f), {}};
    Body3 tbl{BodyKind3::kFurniture, 1, kTableId, box(0.5f, 1.7f, 0, 1.5f, 2.3f, 0.72f), {}};
    // The table's regions, moved to (1, 2).
    for (Box3 b : table().top_surfaces) tbl.furniture.top_surfaces.push_back(moved(b, 1, 2));
    for (Box3 b : table().under_spaces) tbl.furniture.under_spaces.push_back(moved(b, 1, 2));
    Body3 shf{BodyKind3::kFurniture, 2, kShelfId, box(-2.4f, -0.175f, 0, -1.6f, 0.175f, 1.2f), {}};
    for (Box3 b : shelf().cavities) shf.furniture.cavities.push_back(moved(b, -2, 0));
    for (Box3 b : shelf().top_surfaces) shf.furniture.top_surfaces.push_back(moved(b, -2, 0));
    // Objects first in the input: the builder still puts furniture first.
    bodies = {Body3{BodyKind3::kObject, 3, kApple, cube_at(0.95f, 1.95f, 0.72f), {}},
              room,
              Body3{BodyKind3::kObject, 4, kBook, box(0.9f, 1.9f, 0, 1.06f, 2.13f, 0.03f), {}},
              tbl,
              Body3{BodyKind3::kObject, 5, kCup, cube_at(-2.05f, -0.05f, 0.02f), {}},
              shf,
              Body3{BodyKind3::kObject, 6, kShoe, cube_at(2, -2, 0), {}}};
    contacts = {{kApple, kTableId, {0, 0, 1}},
                {kShelfId, kCup, {0, 0, -1}},
                {kBook, kTableId, {1, 0, 0}}};  // the book touches a leg, from the side
  }
  static Box3 moved(Box3 b, float dx, float dy) {
    b.min[0] += dx, b.max[0] += dx, b.min[1] += dy, b.max[1] += dy;
    return b;
  }
};

TEST(BuildGraph3D, NodesGroupedAndTyped) {
  const Scene s;
  SceneGraph g;
  build_graph_3d(s.bodies, s.contacts, {}, &g);
  ASSERT_EQ(g.num_nodes(), 7);
  const NodeType types[] = {NodeType::kRoom,   NodeType::kPlane,  NodeType::kPlane,
                            NodeType::kObject, NodeType::kObject, NodeType::kObject,
                            NodeType::kObject};
  const int ids[] = {Scene::kRoomId, Scene::kTableId, Scene::kShelfId, Scene::kApple,
                     Scene::kBook,   Scene::kCup,     Scene::kShoe};
  const int cats[] = {0, 1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(g.nodes[i].type, types[i]) << i;
    EXPECT_EQ(g.nodes[i].body_id, ids[i]) << i;
    EXPECT_EQ(g.nodes[i].category, cats[i]) << i;
  }
}

TEST(BuildGraph3D, EdgesContainsThenRelations) {
  const Scene s;
  SceneGraph g;
  build_graph_3d(s.bodies, s.contacts, {}, &g);
  std::vector<Edge> want;
  for (int k = 1; k < 7; ++k) want.push_back({0, k, EdgeType::kContains});
  want.push_back({3, 1, EdgeType::kOnTop});   // apple on the table
  want.push_back({4, 1, EdgeType::kUnder});   // book under the table
  want.push_back({5, 2, EdgeType::kInside});  // cup inside the shelf
  ASSERT_EQ(g.num_edges(), static_cast<int>(want.size()));
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(g.edges[i].src, want[i].src) << i;
    EXPECT_EQ(g.edges[i].dst, want[i].dst) << i;
    EXPECT_EQ(g.edges[i].type, want[i].type) << i;
  }
}

TEST(BuildGraph3D, BodiesOutsideTheRoomAreNotContained) {
  Scene s;
  s.bodies[6].box = cube_at(5, 0, 0);  // the shoe, out of the room
  SceneGraph g;
  build_graph_3d(s.bodies, s.contacts, {}, &g);
  for (const Edge& e : g.edges) EXPECT_FALSE(e.type == EdgeType::kContains && e.dst == 6);
}

// Doorways come last, typed room, with `contains` from the rooms they join:
// two rooms side by side (x < 0 and x > 0.1, a wall between) and a third
// behind the second; the doorway in the first wall joins the first two only.
TEST(BuildGraph3D, DoorwaysLastWithContainsFromTheRoomsTheyJoin) {
  const Body3 west{BodyKind3::kRoom, 10, -1, box(-4, 0, 0, 0, 4, 2.5f), {}};
  const Body3 east{BodyKind3::kRoom, 11, -1, box(0.1f, 0, 0, 4.1f, 4, 2.5f), {}};
  const Body3 north{BodyKind3::kRoom, 12, -1, box(0.1f, 4.1f, 0, 4.1f, 8.1f, 2.5f), {}};
  const Body3 door{BodyKind3::kDoorway, 13, -1, box(0, 1.5f, 0, 0.1f, 2.5f, 2.5f), {}};
  const Body3 cup{BodyKind3::kObject, 5, 7, cube_at(-1, 1, 0), {}};
  SceneGraph g;
  build_graph_3d({door, west, cup, east, north}, {}, {}, &g);
  ASSERT_EQ(g.num_nodes(), 5);
  EXPECT_EQ(g.nodes[4].category, 13);
  EXPECT_EQ(g.nodes[4].type, NodeType::kRoom);
  EXPECT_FLOAT_EQ(g.nodes[4].size[2], 2.5f);
  std::vector<std::pair<int, int>> contains;
  for (const Edge& e : g.edges)
    if (e.type == EdgeType::kContains) contains.emplace_back(e.src, e.dst);
  // The cup in the west room; the doorway in the west and east rooms, not the north one.
  const std::vector<std::pair<int, int>> want = {{0, 3}, {0, 4}, {1, 4}};
  EXPECT_EQ(contains, want);
  // Without the doorway the rest of the graph is what it was.
  SceneGraph without;
  build_graph_3d({west, cup, east, north}, {}, {}, &without);
  EXPECT_EQ(without.num_nodes(), 4);
  EXPECT_EQ(without.num_edges(), 1);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(without.nodes[i].category, g.nodes[i].category);
  EXPECT_TRUE(doorway_joins_room_3d(door.box, west.box));
  EXPECT_FALSE(doorway_joins_room_3d(door.box, north.box));
}

TEST(BuildGraph3D, PositionsAndSizesInTheAgentFrame) {
  const Scene s;
  SceneGraph g;
  // Agent at (1, 0) with eyes 1.5 m up, facing +y: forward is world +y, left is world -x.
  const float pi = 3.14159265f;
  build_graph_3d(s.bodies, s.contacts, {{1.f, 0.f, 1.5f}, pi / 2}, &g);
  const Node& table_node = g.nodes[1];  // world centre (1, 2, 0.36), extent (1.0, 0.6, 0.72)
  EXPECT_NEAR(table_node.position[0], 2.f, 1e-5f);
  EXPECT_NEAR(table_node.position[1], 0.f, 1e-5f);
  EXPECT_NEAR(table_node.position[2], 0.36f - 1.5f, 1e-5f);
  EXPECT_NEAR(table_node.size[0], 0.6f, 1e-5f);
  EXPECT_NEAR(table_node.size[1], 1.0f, 1e-5f);
  EXPECT_NEAR(table_node.size[2], 0.72f, 1e-5f);
  const Node& shoe = g.nodes[6];  // world centre (2.05, -1.95): 1.95 behind, 1.05 to the right
  EXPECT_NEAR(shoe.position[0], -1.95f, 1e-5f);
  EXPECT_NEAR(shoe.position[1], -1.05f, 1e-5f);
  // Yaw 0 at the origin: agent frame = world frame.
  build_graph_3d(s.bodies, s.contacts, {}, &g);
  EXPECT_NEAR(g.nodes[1].position[0], 1.f, 1e-6f);
  EXPECT_NEAR(g.nodes[1].position[1], 2.f, 1e-6f);
  EXPECT_NEAR(g.nodes[1].size[0], 1.0f, 1e-6f);
  EXPECT_NEAR(g.nodes[0].size[2], 2.5f, 1e-6f);
}

TEST(BuildGraph3D, RebuildingReusesTheGraph) {
  const Scene s;
  SceneGraph a, b;
  build_graph_3d(s.bodies, s.contacts, {}, &a);
  b = a;
  build_graph_3d(s.bodies, s.contacts, {}, &b);  // cleared, not appended to
  EXPECT_TRUE(a == b);
}

}  // namespace
}  // namespace relnav
