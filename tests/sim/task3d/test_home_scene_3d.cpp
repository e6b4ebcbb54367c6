#include "sim/task3d/home_scene_3d.h"
#include "sim/task3d/oracle_3d.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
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

namespace relnav {
namespace {

Env3DConfig explore_config() {
  Env3DConfig c;
  c.explore = true;
  c.scene.width = c.scene.height = 64;
  c.max_episode_steps = 500;
  return c;
}

// The privileged oracle finds the target across the home from another room,
// and the partial graph holds only rooms the agent has been in or seen into,
// growing as it walks.
TEST(EnvExplore, TheOracleFindsTheTargetFromAnotherRoomAndTheGraphGrowsRoomByRoom) {
  Env3D env(explore_config());
  EXPECT_EQ(env.spec().task, "explore");
  Oracle3D oracle;
  int successes = 0, episodes = 0;
  double spl_sum = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const Observation& first = env.reset(seed);
    ASSERT_NE(env.start_room(), env.target_room());
    const int rooms = static_cast<int>(env.home().rooms.size());
    auto rooms_in_graph = [&](const SceneGraph& g) {
      int n = 0;
      for (const Node& node : g.nodes) n += node.type == NodeType::kRoom;
      return n;
    };
    // A room is in the graph once the agent has stood in it or seen a body
    // in it (through a doorway, too), and not before.
    std::vector<int> visited(static_cast<size_t>(rooms), 0);
    auto check_rooms = [&](const SceneGraph& g) {
      // Stood in: the agent's disc reaches into the room (a doorway: both).
      const Vec3f& p = env.agent().position;
      for (int r = 0; r < rooms; ++r)
        if (rect_distance(p[0], p[1], env.home().rooms[static_cast<size_t>(r)].interior) < env.config().agent_radius)
          visited[static_cast<size_t>(r)] = 1;
      int expected = 0;
      for (int r = 0; r < rooms; ++r) {
        bool known = visited[static_cast<size_t>(r)] != 0;
        for (int id = 1; id <= env.world().num_bodies() && !known; ++id) {
          const Vec3f c = env.world().body(id).aabb.centre();
          known = env.seen(id) && env.home().room_at(c[0], c[1]) == r;
        }
        EXPECT_EQ(env.room_seen(r), known) << "seed " << seed << ", room " << r;
        expected += known;
      }
      EXPECT_EQ(rooms_in_graph(g), expected) << "seed " << seed;
      return expected;
    };
    EXPECT_TRUE(env.room_seen(env.start_room()));
    int before = check_rooms(first.graph);
    EXPECT_LT(before, rooms) << "seed " << seed << ": the whole home known from the start";
    StepOutput out;
    do {
      out = env.step(oracle.act(env));
      const int now = check_rooms(out.observation->graph);
      EXPECT_GE(now, before);
      before = now;
    } while (!out.done);
    // The episode's rooms: those stood in, the goal's among them.
    EXPECT_EQ(out.info.rooms_entered, std::count(visited.begin(), visited.end(), 1)) << "seed " << seed;
    EXPECT_GE(out.info.rooms_entered, 2) << "seed " << seed;
    EXPECT_TRUE(out.info.goal_room_entered) << "seed " << seed;
    ++episodes;
    successes += out.info.success;
    spl_sum += out.info.spl;
    EXPECT_TRUE(out.info.success) << "seed " << seed << " (" << env.scene().goal.text << "): outcome "
                                  << static_cast<int>(out.info.outcome) << " after " << out.info.episode_steps << " steps";
    EXPECT_TRUE(env.room_seen(env.target_room()));
  }
  std::printf("explore oracle: SR %.2f, SPL %.3f over %d episodes\n", double(successes) / episodes, spl_sum / episodes,
              episodes);
}

// A curriculum start lies on the home's floor, in a room or a doorway, and
// the graph holds the room it stands in: the choose region can reach through
// an outer wall, but only the floor the standard start leads to counts.
TEST(EnvExplore, CurriculumStartsStayInsideTheHome) {
  Env3DConfig c = explore_config();
  c.home.layout.min_rooms = c.home.layout.max_rooms = 9;
  c.curriculum_start_prob = 1.f;
  Env3D env(c);
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const Observation& o = env.reset(seed);
    const Vec3f& p = env.agent().position;
    bool on_floor = false;
    for (const RoomPlan& r : env.home().rooms) on_floor |= rect_distance(p[0], p[1], r.interior) < c.agent_radius;
    EXPECT_TRUE(on_floor) << "seed " << seed << ": a start at (" << p[0] << ", " << p[1] << ") outside the home";
    EXPECT_GE(o.graph.num_nodes(), 1) << "seed " << seed;
    EXPECT_TRUE(std::isfinite(env.goal_distance())) << "seed " << seed;
  }
}

// A far curriculum start draws its own distance up to
// curriculum_far_distance, so starts near the target stay common when the
// reach spans the home; drawn by cell over the same reach, near ones are
// rare. Its heading is drawn too. The start lies in the home, the same seed
// gives the same start, and evaluation never uses it.
TEST(EnvExplore, AFarCurriculumStartKeepsNearStartsCommonAcrossTheHome) {
  Env3DConfig by_cell = explore_config();
  by_cell.curriculum_start_prob = 1.f;
  by_cell.curriculum_start_distance = 10.f;  // the near start's largest reach
  Env3DConfig far_cfg = explore_config();
  far_cfg.curriculum_far_prob = 1.f;
  far_cfg.curriculum_far_distance = 20.f;
  Env3D cells(by_cell), far(far_cfg), again(far_cfg);
  int near_cells = 0, near_far = 0, far_far = 0, facing = 0;
  const int n = 60;
  for (uint64_t seed = 0; seed < static_cast<uint64_t>(n); ++seed) {
    cells.reset(seed);
    far.reset(seed);
    again.reset(seed);
    ASSERT_EQ(far.agent().position, again.agent().position) << "seed " << seed;
    const Vec3f& p = far.agent().position;
    bool on_floor = false;
    for (const RoomPlan& r : far.home().rooms) on_floor |= rect_distance(p[0], p[1], r.interior) < by_cell.agent_radius;
    EXPECT_TRUE(on_floor) << "seed " << seed;
    const Vec3f target = far.world().body(far.scene().target_id).aabb.centre();
    facing += far.yaw_deg() == lattice_heading(heading_to(p, target), by_cell.turn_deg);
    near_cells += cells.goal_distance() < 1.f;
    near_far += far.goal_distance() < 1.f;
    far_far += far.goal_distance() >= 4.f;
  }
  std::printf("of %d starts: %d within 1 m drawn by cell within 10 m, %d drawn far within 20 m (%d at 4 m or more)\n",
              n, near_cells, near_far, far_far);
  EXPECT_GE(near_far, near_cells + n / 12);
  EXPECT_GE(far_far, n / 6);
  EXPECT_LT(facing, n / 4) << "a far start's heading is drawn, not turned to the target";
  // Evaluation's settings drop it: the standard start.
  Env3DConfig eval_cfg = far_cfg;
  eval_cfg.curriculum_far_prob = 0;
  Env3D standard(eval_cfg), plain(explore_config());
  standard.reset(3);
  plain.reset(3);
  EXPECT_EQ(standard.agent().position, plain.agent().position);
}

// room_reward is paid on the step the agent first stands in a room, once per
// room, never for the start's: the oracle's walk with and without it differs
// by exactly that on every step.
TEST(EnvExplore, TheRoomRewardIsPaidOncePerNewRoomEntered) {
  Env3DConfig paid = explore_config();
  paid.room_reward = 0.5f;
  Env3D with(paid), without(explore_config());
  Oracle3D oracle;
  for (uint64_t seed : {0, 3, 7}) {
    with.reset(seed);
    without.reset(seed);
    const size_t rooms = with.home().rooms.size();
    std::vector<int> stood(rooms, 0);
    auto newly_entered = [&] {
      int n = 0;
      const Vec3f& p = with.agent().position;
      for (size_t r = 0; r < rooms; ++r)
        if (!stood[r] && rect_distance(p[0], p[1], with.home().rooms[r].interior) < paid.agent_radius) stood[r] = 1, ++n;
      return n;
    };
    newly_entered();  // the start's rooms
    int paid_rooms = 0;
    StepOutput a, b;
    do {
      const int act = oracle.act(with);
      a = with.step(act);
      b = without.step(act);
      const int entered = newly_entered();
      paid_rooms += entered;
      ASSERT_FLOAT_EQ(a.reward - b.reward, 0.5f * static_cast<float>(entered)) << "seed " << seed;
    } while (!a.done);
    EXPECT_TRUE(a.info.success) << "seed " << seed;
    EXPECT_GE(paid_rooms, 1) << "seed " << seed << ": the target's room is another than the start's";
    // A teleport pays nothing, now or on the next move: the rooms it lands in count as entered.
    with.reset(seed);
    without.reset(seed);
    std::fill(stood.begin(), stood.end(), 0);
    const Witness3D& w = with.witness();
    const AgentPose3 there{w.position, static_cast<float>(w.yaw_deg * 3.14159265358979323846 / 180.0)};
    with.set_agent_pose(there);
    without.set_agent_pose(there);
    newly_entered();
    for (int act : {kActTurnLeft, kActTurnLeft, kActForward, kActForward}) {
      a = with.step(act);
      b = without.step(act);
      ASSERT_FLOAT_EQ(a.reward - b.reward, 0.5f * static_cast<float>(newly_entered())) << "seed " << seed;
    }
  }
}

// The pre-mapped graph holds every room, piece and object from the first step
// but the target and the twin, which join it when seen; the episode itself
// (poses, rewards, the oracle's walk) is the same as without it.
TEST(EnvExplore, ThePremappedGraphHoldsAllButTheTargetAndTwinFromTheStart) {
  Env3DConfig cfg = explore_config();
  cfg.premap = true;
  Env3D mapped(cfg);
  Env3D plain(explore_config());
  for (uint64_t seed : {0, 5}) {
    const Observation& first = mapped.reset(seed);
    plain.reset(seed);
    const World3D& w = mapped.world();
    std::set<int> in_graph;
    int rooms = 0;
    for (const Node& n : first.graph.nodes) {
      rooms += n.type == NodeType::kRoom;
      if (n.body_id > 0) in_graph.insert(n.body_id);
    }
    EXPECT_EQ(rooms, static_cast<int>(mapped.home().rooms.size()));
    for (const BodyInfo& b : w.infos()) {
      if (b.kind == AssetKind::kStructure) continue;
      const bool hidden = b.id == mapped.scene().target_id || b.id == mapped.scene().twin_id;
      EXPECT_EQ(in_graph.count(b.id) == 1, !hidden || mapped.seen(b.id)) << "seed " << seed << ", body " << b.id;
    }
    Oracle3D oracle;
    StepOutput a, p;
    do {
      const int act = oracle.act(mapped);
      a = mapped.step(act);
      p = plain.step(act);
      ASSERT_EQ(a.reward, p.reward);
      ASSERT_EQ(mapped.agent().position, plain.agent().position);
    } while (!a.done);
    EXPECT_TRUE(a.info.success) << "seed " << seed;
    EXPECT_TRUE(mapped.seen(mapped.scene().target_id));
  }
}

// Doorway nodes: a doorway joins the graph once the agent has stood in a room
// it joins (every doorway with premap), after the other nodes, with
// `contains` from the rooms of the graph it joins; the episode and the rest
// of the graph are what they are without them.
TEST(EnvExplore, DoorwayNodesJoinTheGraphWithTheRoomsEntered) {
  Env3DConfig cfg = explore_config();
  cfg.doorway_nodes = true;
  Env3D with(cfg), without(explore_config());
  const int doorway = with.spec().vocabulary.id("doorway");
  ASSERT_GE(doorway, 0);
  EXPECT_EQ(without.spec().vocabulary.id("doorway"), -1);
  EXPECT_GT(with.spec().max_nodes, without.spec().max_nodes);
  Oracle3D oracle;
  for (uint64_t seed : {0, 4, 9}) {
    with.reset(seed);
    without.reset(seed);
    const HomeLayout& home = with.home();
    std::vector<int> stood(home.rooms.size(), 0);
    size_t most = 0;
    StepOutput a, b;
    do {
      const Vec3f& p = with.agent().position;
      for (size_t r = 0; r < home.rooms.size(); ++r)
        if (rect_distance(p[0], p[1], home.rooms[r].interior) < cfg.agent_radius) stood[r] = 1;
      const SceneGraph& g = with.observation().graph;
      const SceneGraph& plain = without.observation().graph;
      size_t known = 0;
      for (const Doorway& d : home.doors)
        known += stood[static_cast<size_t>(d.room_a)] || stood[static_cast<size_t>(d.room_b)];
      ASSERT_EQ(g.num_nodes(), plain.num_nodes() + static_cast<int>(known)) << "seed " << seed;
      ASSERT_LE(g.num_nodes(), with.spec().max_nodes);
      ASSERT_LE(g.num_edges(), with.spec().max_edges);
      for (int i = 0; i < plain.num_nodes(); ++i)
        ASSERT_EQ(g.nodes[static_cast<size_t>(i)].category, plain.nodes[static_cast<size_t>(i)].category);
      for (int i = plain.num_nodes(); i < g.num_nodes(); ++i) {
        ASSERT_EQ(g.nodes[static_cast<size_t>(i)].category, doorway);
        int from_rooms = 0;
        for (const Edge& e : g.edges) from_rooms += e.dst == i && e.type == EdgeType::kContains;
        ASSERT_GE(from_rooms, 1) << "seed " << seed << ": a doorway of a room entered, that room in the graph";
        ASSERT_LE(from_rooms, 2);
      }
      most = std::max(most, known);
      const int act = oracle.act(with);
      a = with.step(act);
      b = without.step(act);
      ASSERT_EQ(a.reward, b.reward);
      ASSERT_EQ(with.agent().position, without.agent().position);
    } while (!a.done);
    EXPECT_TRUE(a.info.success) << "seed " << seed;
    EXPECT_GT(most, 1u) << "seed " << seed << ": the walk crossed a doorway";
  }
  cfg.premap = true;
  Env3D mapped(cfg);
  mapped.reset(4);
  int doorways = 0;
  for (const Node& n : mapped.observation().graph.nodes) doorways += n.category == doorway;
  EXPECT_EQ(doorways, static_cast<int>(mapped.home().doors.size()));
}

}  // namespace
}  // namespace relnav
