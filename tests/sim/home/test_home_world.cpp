#include "sim/home/home_world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/asset/vocabulary_3d.h"
#include "sim/physics/world_3d.h"
#include "sim/task3d/scene_3d.h"

namespace relnav {
namespace {

// The home as a Bullet world: its walls where the plan has them, a typed room
// node per room, and an object dropped in each room settling on the floor in
// that room's node.
TEST(HomeWorld, WallsRoomsAndFloorStandWhereThePlanSays) {
  const HomeLayout home = generate_home_layout({}, 5);
  WorldSpec spec = home_world_spec(home);
  ASSERT_EQ(spec.rooms.size(), home.rooms.size());
  ASSERT_EQ(spec.bodies.size(), home.rooms.size() + home.walls.size());
  const int first_wall = static_cast<int>(home.rooms.size()) + 1;
  for (size_t i = 0; i < home.rooms.size(); ++i) {
    const Vec3f c = spec.rooms[i].box.centre();
    spec.bodies.push_back(object_spec("box_" + std::to_string(i), "box", {c[0], c[1], 0.05f}));
  }
  World3D w(shared_default_catalog(), spec);
  EXPECT_TRUE(w.settle().settled);
  for (size_t i = 0; i < home.walls.size(); ++i) {
    const Box3& box = w.body(first_wall + static_cast<int>(i)).aabb;
    EXPECT_NEAR(box.min[0], home.walls[i].x0, 1e-4f);
    EXPECT_NEAR(box.max[1], home.walls[i].y1, 1e-4f);
    EXPECT_NEAR(box.max[2], home.wall_height, 1e-4f);
  }
  const std::vector<Body3> bodies = w.graph_bodies();
  for (size_t i = 0; i < home.rooms.size(); ++i) {
    ASSERT_EQ(bodies[i].kind, BodyKind3::kRoom);
    EXPECT_EQ(vocabulary_home().name(bodies[i].category), room_type_name(home.rooms[i].type));
  }
  SceneGraph g;
  w.build_graph({}, &g);
  const int rooms = static_cast<int>(home.rooms.size());
  for (int i = 0; i < rooms; ++i) {
    const int box_id = first_wall + static_cast<int>(home.walls.size()) + i;
    EXPECT_NEAR(w.body(box_id).aabb.min[2], 0.f, 0.01f);
    // The box's node is contained in its own room's node, and in no other.
    int node = -1;
    for (int n = 0; n < g.num_nodes(); ++n)
      if (g.nodes[n].body_id == box_id) node = n;
    ASSERT_GE(node, 0);
    for (const Edge& e : g.edges) {
      if (e.type == EdgeType::kContains && e.dst == node) {
        EXPECT_EQ(e.src, i);
      }
    }
  }
}

}  // namespace
}  // namespace relnav
