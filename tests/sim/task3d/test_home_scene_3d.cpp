#include "sim/task3d/home_scene_3d.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <set>
#include <stdexcept>

#include "sim/asset/vocabulary_3d.h"

namespace relnav {
namespace {

Scene3DConfig base64() {
  Scene3DConfig b;
  b.width = b.height = 64;
  return b;
}

// Every home scene reads as its goal says, whatever the seed: the target in
// the goal relation to furniture of the goal's kind in a room of the goal's
// type, a twin of its category that differs in relation, kind or room type,
// the start in another room.
TEST(HomeScene3D, ScenesReadAsTheirGoalsSayOverManySeeds) {
  const HomeSceneConfig cfg;
  std::set<std::string> kinds, relations;
  double slowest = 0, total = 0;
  const int n = 60;
  for (uint64_t seed = 0; seed < n; ++seed) {
    const auto t0 = std::chrono::steady_clock::now();
    const HomeScene3D h = generate_home_scene_3d(base64(), cfg, shared_default_catalog(), seed);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    slowest = std::max(slowest, ms);
    total += ms;
    const Scene3D& sc = h.scene;
    ASSERT_EQ(verify_home_scene_3d(h), "") << "seed " << seed;
    EXPECT_NE(h.start_room, h.target_room);
    const World3D& w = *sc.world;
    EXPECT_EQ(w.relation(sc.target_id, sc.target_furniture_id), sc.goal.relation);
    EXPECT_EQ(w.info(sc.target_id).category, w.info(sc.twin_id).category);
    const RoomType goal_room = h.layout.rooms[h.target_room].type, twin_room = h.layout.rooms[h.twin_room].type;
    EXPECT_TRUE(sc.twin_relation != sc.goal.relation || h.twin_furniture != sc.furniture || twin_room != goal_room)
        << "seed " << seed << ": the twin matches the goal";
    EXPECT_EQ(vocabulary_home().name(sc.goal.room_category), room_type_name(goal_room));
    EXPECT_NE(sc.goal.text.find(" in "), std::string::npos) << sc.goal.text;
    for (int f : h.furniture_ids) {
      const int room = h.layout.room_at(w.body(f).aabb.centre()[0], w.body(f).aabb.centre()[1]);
      ASSERT_GE(room, 0) << w.info(f).name;
      const auto& allowed = furniture_for_room(h.layout.rooms[room].type);
      EXPECT_NE(std::find(allowed.begin(), allowed.end(), w.info(f).category), allowed.end()) << w.info(f).name;
      kinds.insert(w.info(f).category);
    }
    relations.insert(edge_type_name(sc.goal.relation));
    EXPECT_EQ(static_cast<int>(sc.distractor_ids.size()), cfg.num_distractors);
  }
  std::printf("home scenes: %.1f ms mean, %.1f ms slowest (generation, settling, checks; %d seeds)\n", total / n, slowest,
              n);
  EXPECT_EQ(kinds.size(), 7u);  // every kind appears somewhere
  EXPECT_EQ(relations.size(), 3u);
}

TEST(HomeScene3D, TheSameSeedGivesBitwiseTheSameScene) {
  const HomeSceneConfig cfg;
  const HomeScene3D a = generate_home_scene_3d(base64(), cfg, shared_default_catalog(), 11);
  const HomeScene3D b = generate_home_scene_3d(base64(), cfg, shared_default_catalog(), 11);
  ASSERT_EQ(a.scene.world->num_bodies(), b.scene.world->num_bodies());
  for (int id = 1; id <= a.scene.world->num_bodies(); ++id)
    EXPECT_EQ(std::memcmp(&a.scene.world->body(id).pose, &b.scene.world->body(id).pose, sizeof(Pose3)), 0) << id;
  EXPECT_EQ(a.scene.goal.text, b.scene.goal.text);
  EXPECT_EQ(a.scene.agent.position, b.scene.agent.position);
}

TEST(HomeScene3D, BadSettingsAreOneLineErrors) {
  auto refused = [](auto change, const std::string& words) {
    HomeSceneConfig cfg;
    change(cfg);
    try {
      generate_home_scene_3d(base64(), cfg, shared_default_catalog(), 1);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused([](HomeSceneConfig& c) { c.layout.min_rooms = 7, c.layout.max_rooms = 3; }, "rooms must be a range");
  refused([](HomeSceneConfig& c) { c.num_distractors = 61; }, "num_distractors");
  refused([](HomeSceneConfig& c) { c.min_furniture = 0; }, "furniture per room");
  refused([](HomeSceneConfig& c) { c.door_clearance = -1; }, "door_clearance");
}

}  // namespace
}  // namespace relnav
