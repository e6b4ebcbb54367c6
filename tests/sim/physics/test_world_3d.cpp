#include "sim/physics/world_3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "sim/task3d/scene_3d.h"

namespace relnav {
namespace {

std::shared_ptr<const AssetCatalog> catalog() { return shared_default_catalog(); }

// A room with one piece of furniture at (1.5, 0), open front towards -x.
WorldSpec room_with(const std::string& furniture) {
  WorldSpec s = room_spec({6, 6, 2.5f});
  s.bodies.push_back(body_spec(furniture, furniture, {1.5f, 0, 0}, -1));
  return s;
}

// The world-space flat support or cavity of `furniture` named `region`.
Box3 region_of(const World3D& w, int furniture, const std::string& region) {
  for (const WorldRegion& r : w.info(furniture).supports)
    if (r.name == region) return r.box;
  for (const WorldRegion& r : w.info(furniture).cavities)
    if (r.name == region) return r.box;
  throw std::runtime_error("no region " + region);
}

// Drops `asset` 1 cm above the centre of the flat box `surface`.
BodySpec drop_on(const World3D& probe, const std::string& asset, const Box3& surface) {
  const Asset& a = probe.catalog().at(asset);
  const Vec3f c = surface.centre();
  return object_spec(asset, asset, {c[0], c[1], surface.max[2] + 0.01f - a.local_aabb.min[2]});
}

// Runs one object dropped onto `region` of `furniture` and returns the world, settled.
World3D drop_and_settle(const std::string& furniture, const std::string& region, const std::string& object,
                        SettleResult* r) {
  WorldSpec s = room_with(furniture);
  const World3D probe(catalog(), s);
  Box3 surface = region_of(probe, 6, region);
  surface.max[2] = surface.min[2];  // a cavity's floor
  s.bodies.push_back(drop_on(probe, object, surface));
  World3D w(catalog(), s);
  *r = w.settle();
  return w;
}

TEST(World3D, RoomBodiesHaveStableIdsInCreationOrder) {
  const World3D w(catalog(), room_with("shelf"));
  ASSERT_EQ(w.num_bodies(), 6);
  const char* names[] = {"floor", "wall_front", "wall_back", "wall_left", "wall_right", "shelf"};
  for (int id = 1; id <= 6; ++id) {
    EXPECT_EQ(w.info(id).id, id);
    EXPECT_EQ(w.info(id).name, names[id - 1]);
    EXPECT_EQ(w.find(names[id - 1]), id);
  }
  EXPECT_EQ(w.find("nope"), 0);
  EXPECT_THROW(w.body(0), std::out_of_range);
  EXPECT_THROW(w.body(7), std::out_of_range);
  EXPECT_EQ(w.info(6).category_id, vocabulary_3d().id("shelf"));
  EXPECT_EQ(w.info(1).category_id, 0);  // structures belong to the room
  // The floor's top is z = 0 and the front wall's inner face x = 3.
  EXPECT_FLOAT_EQ(w.body(1).aabb.max[2], 0.f);
  EXPECT_FLOAT_EQ(w.body(2).aabb.min[0], 3.f);
  // Turned -90 degrees: the shelf's 0.8 m width runs along y, its open front faces -x.
  const Box3& b = w.body(6).aabb;
  EXPECT_NEAR(b.max[1] - b.min[1], 0.8f, 1e-5f);
  EXPECT_NEAR(b.max[0] - b.min[0], 0.35f, 1e-5f);
  const Box3 level = region_of(w, 6, "level_1");
  EXPECT_NEAR(level.min[0], 1.5f - 0.175f, 1e-5f);  // open side (asset -y) at the front, x small
  EXPECT_NEAR(level.min[2], 0.42f, 1e-6f);
}

TEST(World3D, BowlDroppedOnCabinetTopSettlesOnTop) {
  SettleResult r;
  const World3D w = drop_and_settle("cabinet", "top", "bowl", &r);
  EXPECT_TRUE(r.settled) << r.steps << " steps";
  const int bowl = 7;
  EXPECT_NEAR(w.body(bowl).aabb.min[2], 0.8f, 0.01f);
  EXPECT_EQ(w.relation(bowl, 6), EdgeType::kOnTop);
  EXPECT_TRUE(contact_from_above(w.contacts(), bowl, 6));
  // Resting upright and still.
  EXPECT_NEAR(std::fabs(w.body(bowl).pose.orientation[3]), 1.f, 1e-3f);
  for (float v : w.body(bowl).linear_velocity) EXPECT_LT(std::fabs(v), 0.01f);
}

TEST(World3D, BowlOnInnerBoardReadsInside) {
  SettleResult r;
  const World3D w = drop_and_settle("cabinet", "board", "bowl", &r);
  EXPECT_TRUE(r.settled);
  EXPECT_NEAR(w.body(7).aabb.min[2], 0.41f, 0.01f);
  EXPECT_EQ(w.relation(7, 6), EdgeType::kInside);
  // It rests on the cabinet too, but inside takes precedence.
  EXPECT_TRUE(contact_from_above(w.contacts(), 7, 6));
}

TEST(World3D, BowlOnFloorUnderTableReadsUnder) {
  SettleResult r;
  const World3D w = drop_and_settle("table", "under", "bowl", &r);
  EXPECT_TRUE(r.settled);
  EXPECT_NEAR(w.body(7).aabb.min[2], 0.f, 0.01f);
  EXPECT_EQ(w.relation(7, 6), EdgeType::kUnder);
  EXPECT_TRUE(contact_from_above(w.contacts(), 7, 1));  // on the floor
  EXPECT_FALSE(contact_from_above(w.contacts(), 7, 6));
}

TEST(World3D, EveryObjectRestsOnTheShelfTop) {
  for (const char* obj : {"bowl", "cup", "apple", "box", "bottle", "book", "shoe"}) {
    SettleResult r;
    const World3D w = drop_and_settle("shelf", "top", obj, &r);
    EXPECT_TRUE(r.settled) << obj;
    EXPECT_EQ(w.relation(7, 6), EdgeType::kOnTop) << obj;
    EXPECT_NEAR(w.body(7).aabb.min[2], 1.2f, 0.01f) << obj;
  }
}

// The homes' furniture holds what its regions say: an object dropped on each
// support, or on the floor of each under-space, reads back in that relation
// by the same rules (contacts and boxes) as the directed task's furniture.
TEST(World3D, HomeFurnitureHoldsObjectsInTheRelationsItsRegionsOffer) {
  for (const char* furniture : {"counter", "bed", "sofa", "nightstand"}) {
    const World3D probe(catalog(), room_with(furniture));
    std::vector<std::pair<std::string, EdgeType>> regions;
    for (const WorldRegion& r : probe.info(6).supports) regions.emplace_back(r.name, r.relation);
    for (const WorldRegion& r : probe.info(6).cavities)
      if (r.relation == EdgeType::kUnder) regions.emplace_back(r.name, r.relation);
    ASSERT_FALSE(regions.empty()) << furniture;
    for (const auto& [region, relation] : regions)
      for (const char* obj : {"bowl", "box", "book"}) {
        SettleResult r;
        const World3D w = drop_and_settle(furniture, region, obj, &r);
        EXPECT_TRUE(r.settled) << furniture << " " << region << " " << obj;
        EXPECT_EQ(w.relation(7, 6), relation) << furniture << " " << region << " " << obj;
      }
  }
}

TEST(World3D, ContactNormalsPointFromBToA) {
  SettleResult r;
  const World3D w = drop_and_settle("cabinet", "top", "box", &r);
  int seen = 0;
  for (const Contact3& c : w.contacts()) {
    if (!((c.body_a == 7 && c.body_b == 6) || (c.body_a == 6 && c.body_b == 7))) continue;
    ++seen;
    const float up = c.body_a == 7 ? c.normal_on_b[2] : -c.normal_on_b[2];  // into the box
    EXPECT_GT(up, 0.99f);
  }
  EXPECT_GE(seen, 3);  // a box resting flat: several manifold points
}

TEST(World3D, GraphHasRoomFurnitureObjectsAndRelation) {
  SettleResult r;
  const World3D w = drop_and_settle("table", "top", "cup", &r);
  SceneGraph g;
  w.build_graph(AgentPose3{}, &g);
  ASSERT_EQ(g.num_nodes(), 3);  // room, table, cup; walls and floor are the room
  EXPECT_EQ(g.nodes[0].type, NodeType::kRoom);
  EXPECT_EQ(g.nodes[0].body_id, -1);
  EXPECT_EQ(g.nodes[1].body_id, 6);
  EXPECT_EQ(g.nodes[1].category, vocabulary_3d().id("table"));
  EXPECT_EQ(g.nodes[2].body_id, 7);
  EXPECT_EQ(g.nodes[2].category, vocabulary_3d().id("cup"));
  // Agent frame: the cup is 1.5 m ahead, centred.
  EXPECT_NEAR(g.nodes[2].position[0], 1.5f, 0.05f);
  EXPECT_NEAR(g.nodes[2].position[1], 0.f, 0.05f);
  bool on_top = false;
  for (const Edge& e : g.edges) on_top |= e.src == 2 && e.dst == 1 && e.type == EdgeType::kOnTop;
  EXPECT_TRUE(on_top);
}

// Objects tumbling onto each other: any nondeterminism would show in the bits.
WorldSpec pile() {
  WorldSpec s = room_with("table");
  const char* objs[] = {"bowl", "cup", "apple", "box", "bottle", "book", "shoe"};
  for (int i = 0; i < 7; ++i)
    s.bodies.push_back(object_spec(objs[i] + std::string("_") + std::to_string(i), objs[i],
                                   {1.5f + 0.03f * (i % 3), 0.02f * i - 0.06f, 0.75f + 0.12f * i}, 0.7f * i));
  return s;
}

TEST(World3D, SameSpecGivesBitwiseIdenticalPosesAndImages) {
  World3D a(catalog(), pile()), b(catalog(), pile());
  a.step(300);
  b.step(200);
  b.step(100);  // batching the steps differently changes nothing
  ASSERT_EQ(a.steps_taken(), 300);
  ASSERT_EQ(b.steps_taken(), 300);
  bool moved = false;
  for (int id = 7; id <= a.num_bodies(); ++id) {
    const BodyState &x = a.body(id), &y = b.body(id);
    EXPECT_EQ(std::memcmp(&x.pose, &y.pose, sizeof(Pose3)), 0) << a.info(id).name;
    EXPECT_EQ(std::memcmp(&x.aabb, &y.aabb, sizeof(Box3)), 0) << a.info(id).name;
    moved |= x.pose.position[2] != pile().bodies[static_cast<size_t>(id - 1)].pose.position[2];
  }
  EXPECT_TRUE(moved);
  WorldRenderer r(96, 72);
  Camera cam;
  cam.position = {0, 0, 1.2f};
  cam.forward = {1, 0, -0.4f};
  RenderOutput oa, ob;
  r.render(a, cam, &oa);
  r.render(b, cam, &ob);
  EXPECT_TRUE(oa.rgb == ob.rgb);
  EXPECT_TRUE(oa.depth == ob.depth);
  EXPECT_TRUE(oa.seg == ob.seg);
}

TEST(World3D, SettleGivesUpAtTheStepBound) {
  World3D w(catalog(), pile());
  SettleOptions o;
  o.max_steps = 10;  // still falling
  const SettleResult r = w.settle(o);
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(r.steps, 10);
  EXPECT_EQ(w.steps_taken(), 10);
  EXPECT_NEAR(w.sim_time(), 10.0 / 240, 1e-7);  // time_step is a float
}

TEST(World3D, DepthAtCentreFacingWallIsItsDistance) {
  const World3D w(catalog(), room_spec({6, 6, 2.5f}));
  WorldRenderer r(64, 48);
  RenderOutput out;
  for (float x : {0.f, 1.0f, 2.2f}) {
    Camera cam;
    cam.position = {x, 0.3f, 1.2f};
    cam.forward = {1, 0, 0};
    r.render(w, cam, &out);
    const float d = 3.f - x;  // front wall's inner face at x = 3
    EXPECT_NEAR(*out.depth.at(24, 32), d, 0.01f * d);
    EXPECT_EQ(*out.seg.at(24, 32), w.find("wall_front"));
  }
}

TEST(World3D, RejectsBadSpecs) {
  auto with = [](BodySpec b) {
    WorldSpec s = room_spec({6, 6, 2.5f});
    s.bodies.push_back(b);
    return s;
  };
  EXPECT_THROW(World3D(catalog(), with(body_spec("x", "piano", {1, 0, 0}))), std::invalid_argument);
  EXPECT_THROW(World3D(catalog(), with(body_spec("floor", "table", {1, 0, 0}))), std::invalid_argument);
  BodySpec turned = body_spec("t", "table", {1, 0, 0});
  turned.pose.orientation = quat_from_yaw(0.3f);
  EXPECT_THROW(World3D(catalog(), with(turned)), std::invalid_argument);
  BodySpec scaled = object_spec("b", "bowl", {1, 0, 0.1f});
  scaled.scale = {2, 2, 2};
  EXPECT_THROW(World3D(catalog(), with(scaled)), std::invalid_argument);
  PhysicsOptions bad;
  bad.time_step = 0;
  EXPECT_THROW(World3D(catalog(), room_spec({6, 6, 2.5f}), bad), std::invalid_argument);
  // Quarter turns are fine, however they are written.
  BodySpec q = body_spec("t", "table", {1, 0, 0});
  q.pose.orientation = quat_from_yaw(static_cast<float>(M_PI));
  EXPECT_NO_THROW(World3D(catalog(), with(q)));
}

TEST(World3D, QuarterTurnBoxesAreExact) {
  const Box3 local{{-0.4f, -0.2f, 0}, {0.4f, 0.3f, 1}};
  const Box3 b = transform_box_quarter(local, {1, 2, 0}, -1);  // (x, y) -> (y, -x)
  EXPECT_EQ(b.min[0], 1 - 0.2f);
  EXPECT_EQ(b.max[0], 1 + 0.3f);
  EXPECT_EQ(b.min[1], 2 - 0.4f);
  EXPECT_EQ(b.max[1], 2 + 0.4f);
  const Box3 full = transform_box_quarter(local, {0, 0, 0}, 4);
  EXPECT_EQ(full.min[0], local.min[0]);
  EXPECT_EQ(full.max[1], local.max[1]);
}

}  // namespace
}  // namespace relnav
