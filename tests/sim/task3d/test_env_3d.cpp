#include "sim/task3d/env_3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include "sim/env/batched_env.h"

namespace relnav {
namespace {

constexpr double kPi = 3.14159265358979323846;

Env3DConfig config(const std::string& furniture = "random", int distractors = 4) {
  Env3DConfig c;
  c.scene.furniture = furniture;
  c.scene.num_distractors = distractors;
  return c;
}

float footprint_distance(const Vec3f& p, const Box3& b) {
  const float dx = std::max({b.min[0] - p[0], 0.f, p[0] - b.max[0]});
  const float dy = std::max({b.min[1] - p[1], 0.f, p[1] - b.max[1]});
  return std::sqrt(dx * dx + dy * dy);
}

std::set<int> graph_bodies(const SceneGraph& g) {
  std::set<int> ids;
  for (const Node& n : g.nodes)
    if (n.type != NodeType::kRoom) ids.insert(n.body_id);
  return ids;
}

bool same_bits(const Observation& a, const Observation& b) {
  return a.rgb == b.rgb && a.depth.data.size() == b.depth.data.size() &&
         std::memcmp(a.depth.data.data(), b.depth.data.data(), a.depth.data.size() * sizeof(float)) == 0 &&
         a.graph == b.graph && a.goal.text == b.goal.text;
}

// Puts the agent, facing object `id`, at the pose within choose range (a
// 10 cm lattice) that shows the most of it; false when it is never visible enough.
bool stand_facing(Env3D* env, int id) {
  const Box3& b = env->world().body(id).aabb;
  const Vec3f c = b.centre();
  const float reach = env->config().choose_radius - 0.05f;
  int best = -1;
  AgentPose3 best_pose;
  for (float dx = -reach; dx <= reach; dx += 0.1f)
    for (float dy = -reach; dy <= reach; dy += 0.1f) {
      AgentPose3 pose;
      pose.position = {c[0] + dx, c[1] + dy, 0.f};
      if (!env->collision_free(pose.position) || footprint_distance(pose.position, b) > reach) continue;
      pose.yaw = static_cast<float>(std::atan2(-dy, -dx));
      const int px = env->pixels_from(pose, id);
      if (px > best) best = px, best_pose = pose;
    }
  if (best < env->config().visible_pixel_threshold()) return false;
  env->set_agent_pose(best_pose);
  return env->pixel_counts()[static_cast<size_t>(id)] == best;
}

TEST(Env3D, SpecNamesTheFourActions) {
  Env3D env(config());
  const EnvSpec& s = env.spec();
  EXPECT_EQ(s.task, "3d");
  EXPECT_TRUE(s.has_depth);
  EXPECT_EQ(s.action_names, (std::vector<std::string>{"move_forward", "turn_left", "turn_right", "choose"}));
  EXPECT_EQ(s.max_episode_steps, 100);
  EXPECT_EQ(s.vocabulary.categories, vocabulary_3d().categories);
}

TEST(Env3D, BadConfigNamesTheField) {
  auto expect_bad = [](void (*edit)(Env3DConfig&), const std::string& field) {
    Env3DConfig c;
    edit(c);
    try {
      Env3D env(c);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_bad([](Env3DConfig& c) { c.max_episode_steps = 0; }, "max_episode_steps");
  expect_bad([](Env3DConfig& c) { c.move_step = 0; }, "move_step");
  expect_bad([](Env3DConfig& c) { c.turn_deg = -15; }, "turn_deg");
  expect_bad([](Env3DConfig& c) { c.agent_radius = 0; }, "agent_radius");
  expect_bad([](Env3DConfig& c) { c.choose_radius = -1; }, "choose_radius");
  expect_bad([](Env3DConfig& c) { c.min_visible_pixels = 0; }, "min_visible_pixels");
  expect_bad([](Env3DConfig& c) { c.failure_penalty = NAN; }, "failure_penalty");
  expect_bad([](Env3DConfig& c) { c.scene.num_distractors = 99; }, "num_distractors");
  expect_bad([](Env3DConfig& c) { c.curriculum_start_prob = 1.5f; }, "curriculum_start_prob");
  expect_bad([](Env3DConfig& c) { c.curriculum_start_distance = 11; }, "curriculum_start_distance");
  expect_bad([](Env3DConfig& c) { c.curriculum_far_distance = 51; }, "curriculum_far_distance");
  expect_bad([](Env3DConfig& c) { c.curriculum_far_prob = -0.1f; }, "curriculum_far_prob");
  expect_bad([](Env3DConfig& c) { c.curriculum_start_prob = 0.6f, c.curriculum_far_prob = 0.5f; },
             "curriculum_far_prob");
  expect_bad([](Env3DConfig& c) { c.room_reward = -1; }, "room_reward");
  expect_bad([](Env3DConfig& c) { c.room_reward = INFINITY; }, "room_reward");
  expect_bad([](Env3DConfig& c) { c.doorway_nodes = true; }, "doorway_nodes applies to the exploratory task");
  expect_bad([](Env3DConfig& c) { c.curriculum_start_distance = -1; }, "curriculum_start_distance");
}

TEST(Env3D, VisibleThresholdScalesWithImageArea) {
  Env3DConfig c;
  EXPECT_EQ(c.visible_pixel_threshold(), 10);
  c.scene.width = c.scene.height = 256;
  EXPECT_EQ(c.visible_pixel_threshold(), 40);
  c.scene.width = c.scene.height = 16;
  EXPECT_EQ(c.visible_pixel_threshold(), 1);
}

TEST(Env3D, FirstObservationHasDepthGraphAndGoal) {
  Env3D env(config());
  const Observation& obs = env.reset(3);
  EXPECT_EQ(obs.rgb.height, 128);
  EXPECT_EQ(obs.rgb.channels, 3);
  ASSERT_EQ(obs.depth.data.size(), 128u * 128u);
  // Nothing drawn (above the walls) reads +inf; everything drawn is finite and positive.
  const ImageU16& seg = env.segmentation();
  int nothing = 0;
  for (size_t i = 0; i < seg.data.size(); ++i) {
    const float d = obs.depth.data[i];
    if (seg.data[i] == 0) {
      EXPECT_TRUE(std::isinf(d) && d > 0) << i;
      ++nothing;
    } else {
      EXPECT_TRUE(std::isfinite(d) && d > 0) << i;
    }
  }
  EXPECT_GT(nothing, 0);
  EXPECT_EQ(obs.goal.text, env.scene().goal.text);
  ASSERT_GE(obs.graph.num_nodes(), 1);
  EXPECT_EQ(obs.graph.nodes[0].type, NodeType::kRoom);
  EXPECT_FALSE(env.done());
  EXPECT_GT(env.shortest_path(), 0.5);
  EXPECT_EQ(env.path_length(), 0.0);
}

TEST(Env3D, AgentCannotWalkThroughAShelf) {
  Env3D env(config("shelf"));
  env.reset(1);
  // Heading 45 degrees from the origin hits the left shelf's front face (x = 1.325).
  for (int k = 0; k < 3; ++k) env.step(kActTurnLeft);
  ASSERT_DOUBLE_EQ(env.yaw_deg(), 45.0);
  const BodyState& shelf = env.world().body(env.scene().left_furniture_id);
  Vec3f last{};
  for (int k = 0; k < 12; ++k) {
    env.step(kActForward);
    last = env.agent().position;
    EXPECT_GE(footprint_distance(last, shelf.aabb), env.config().agent_radius - 1e-6f) << "step " << k;
  }
  // It got to the shelf and stayed there: pressed against it within one sub-step.
  EXPECT_LT(footprint_distance(last, shelf.aabb), env.config().agent_radius + 0.02f);
  env.step(kActForward);
  EXPECT_EQ(env.agent().position, last);
  EXPECT_LT(env.path_length(), 12 * 0.25);
}

TEST(Env3D, AgentStopsAtTheWall) {
  Env3D env(config("table"));
  env.reset(2);
  for (int k = 0; k < 12; ++k) env.step(kActTurnLeft);  // facing -x, open floor to the back wall
  ASSERT_DOUBLE_EQ(env.yaw_deg(), 180.0);
  for (int k = 0; k < 20; ++k) env.step(kActForward);
  const Box3& room = env.world().spec().rooms.front().box;
  EXPECT_NEAR(env.agent().position[0], room.min[0] + env.config().agent_radius, 0.011);
  EXPECT_GE(env.agent().position[0], room.min[0] + env.config().agent_radius);
}

TEST(Env3D, TurningChangesYawByExactlyTurnDeg) {
  Env3D env(config());
  env.reset(4);
  const float y0 = env.agent().yaw;
  env.step(kActTurnLeft);
  EXPECT_DOUBLE_EQ(env.yaw_deg(), 15.0);
  EXPECT_NEAR(env.agent().yaw - y0, 15.0 * kPi / 180, 1e-6);
  env.step(kActTurnRight);
  env.step(kActTurnRight);
  EXPECT_DOUBLE_EQ(env.yaw_deg(), -15.0);
  for (int k = 0; k < 24; ++k) env.step(kActTurnLeft);  // a full turn comes back exactly
  EXPECT_DOUBLE_EQ(env.yaw_deg(), -15.0);
  EXPECT_EQ(env.agent().position, (Vec3f{0, 0, 0}));
  EXPECT_EQ(env.path_length(), 0.0);
}

TEST(Env3D, PartialGraphGrowsAndHoldsEverythingInView) {
  Env3D env(config("random", 8));
  env.reset(5);
  const int thr = env.config().visible_pixel_threshold();
  std::set<int> before = graph_bodies(env.observation().graph);
  const int actions[] = {kActTurnLeft, kActTurnLeft, kActTurnLeft, kActTurnLeft, kActTurnLeft, kActTurnLeft,
                         kActForward,  kActForward,  kActTurnRight, kActTurnRight, kActTurnRight, kActTurnRight,
                         kActTurnRight, kActTurnRight, kActTurnRight, kActTurnRight, kActTurnRight, kActForward,
                         kActForward, kActTurnLeft, kActTurnLeft, kActTurnLeft};
  for (int a : actions) {
    env.step(a);
    const SceneGraph& g = env.observation().graph;
    ASSERT_GE(g.num_nodes(), 1);
    EXPECT_EQ(g.nodes[0].type, NodeType::kRoom);
    const std::set<int> now = graph_bodies(g);
    for (int id : before) EXPECT_TRUE(now.count(id)) << "body " << id << " left the graph";
    for (int id = 1; id <= env.world().num_bodies(); ++id) {
      const bool structure = env.world().info(id).kind == AssetKind::kStructure;
      if (env.pixel_counts()[static_cast<size_t>(id)] >= thr && !structure) {
        EXPECT_TRUE(now.count(id)) << "body " << id << " in view but not in the graph";
      }
      EXPECT_EQ(now.count(id) == 1, env.seen(id));
    }
    before = now;
  }
  // Turning round the room showed more than the start did, and never a structure.
  EXPECT_GT(before.size(), 2u);
  for (int id : before) EXPECT_NE(env.world().info(id).kind, AssetKind::kStructure);
  EXPECT_LE(static_cast<int>(before.size()), env.full_graph().num_nodes() - 1);
}

TEST(Env3D, FullGraphsStayWithinTheSpecBounds) {
  // The full graph is what a partial graph can grow to.
  Env3D env(config("random", 8));
  for (uint64_t seed = 0; seed < 12; ++seed) {
    env.reset(seed);
    const SceneGraph& g = env.full_graph();
    ASSERT_EQ(g.num_nodes(), env.spec().max_nodes);
    ASSERT_LE(g.num_edges(), env.spec().max_edges);
  }
}

TEST(Env3D, PartialGraphIsInTheAgentFrame) {
  Env3D env(config());
  env.reset(6);
  const SceneGraph g0 = env.observation().graph;
  ASSERT_GT(g0.num_nodes(), 1);
  env.step(kActTurnLeft);
  const SceneGraph& g1 = env.observation().graph;
  std::map<int, Node> after;
  for (const Node& n : g1.nodes) after[n.body_id] = n;
  const double c = std::cos(15 * kPi / 180), s = std::sin(15 * kPi / 180);
  for (const Node& n : g0.nodes) {
    ASSERT_TRUE(after.count(n.body_id));
    const Node& m = after[n.body_id];
    // A left turn by 15 degrees rotates every agent-frame position by -15 degrees.
    EXPECT_NEAR(m.position[0], c * n.position[0] + s * n.position[1], 1e-4) << n.body_id;
    EXPECT_NEAR(m.position[1], -s * n.position[0] + c * n.position[1], 1e-4) << n.body_id;
    EXPECT_FLOAT_EQ(m.position[2], n.position[2]);
  }
  // And it agrees with the full ground-truth graph for the nodes it holds.
  const SceneGraph full = env.full_graph();
  for (const Node& n : full.nodes)
    if (after.count(n.body_id)) {
      EXPECT_EQ(after[n.body_id].position, n.position);
      EXPECT_EQ(after[n.body_id].category, n.category);
    }
}

TEST(Env3D, ChooseNextToTheTargetSucceeds) {
  for (uint64_t seed : {7u, 8u, 9u}) {
    Env3D env(config());
    env.reset(seed);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + env.scene().goal.text);
    ASSERT_TRUE(stand_facing(&env, env.scene().target_id));
    const StepOutput out = env.step(kActChoose);
    EXPECT_TRUE(out.done);
    EXPECT_FALSE(out.truncated);
    EXPECT_TRUE(out.info.success);
    EXPECT_EQ(env.chosen_id(), env.scene().target_id);
    EXPECT_EQ(out.info.outcome, Outcome::kTarget);
    EXPECT_FLOAT_EQ(out.reward, 10.f - 0.01f);
    EXPECT_EQ(out.info.episode_steps, 1);
    EXPECT_EQ(out.info.spl, 1.0);  // a teleport moves no path
  }
}

// (Seed 8's twin sits deep in a cabinet, never 10 px within reach: no trap.)
TEST(Env3D, ChooseNextToTheTwinFailsWithThePenalty) {
  for (uint64_t seed : {7u, 9u, 11u}) {
    Env3D env(config());
    env.reset(seed);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + env.scene().goal.text);
    ASSERT_TRUE(stand_facing(&env, env.scene().twin_id));
    const StepOutput out = env.step(kActChoose);
    EXPECT_TRUE(out.done);
    EXPECT_FALSE(out.info.success);
    EXPECT_EQ(env.chosen_id(), env.scene().twin_id);
    EXPECT_EQ(out.info.outcome, Outcome::kTwin);
    EXPECT_FLOAT_EQ(out.reward, -5.f - 0.01f);
    EXPECT_EQ(out.info.spl, 0.0);
  }
}

TEST(Env3D, ChooseAtTheStartFindsNothingAndFails) {
  Env3D env(config());
  env.reset(10);
  const StepOutput out = env.step(kActChoose);  // both copies are > 1 m away
  EXPECT_TRUE(out.done);
  EXPECT_FALSE(out.info.success);
  EXPECT_EQ(env.chosen_id(), 0);
  EXPECT_EQ(out.info.outcome, Outcome::kNothing);
  EXPECT_FLOAT_EQ(out.reward, -5.01f);
}

TEST(Env3D, MovesAreRewardedByTheGeodesicDecrease) {
  Env3D env(config());
  env.reset(11);
  float d0 = env.goal_distance();
  for (int k = 0; k < 3; ++k) {
    const StepOutput out = env.step(kActForward);
    const float d1 = env.goal_distance();
    EXPECT_FLOAT_EQ(out.reward, -0.01f + (d0 - d1));
    d0 = d1;
  }
  EXPECT_FLOAT_EQ(env.step(kActTurnLeft).reward, -0.01f);
  EXPECT_NEAR(env.path_length(), 0.75, 1e-5);
}

TEST(Env3D, StepLimitTruncatesAsAFailure) {
  Env3DConfig c = config();
  c.max_episode_steps = 5;
  Env3D env(c);
  env.reset(12);
  for (int k = 0; k < 4; ++k) {
    const StepOutput mid = env.step(kActTurnLeft);
    EXPECT_FALSE(mid.done);
    EXPECT_EQ(mid.info.outcome, Outcome::kNone);
  }
  const StepOutput out = env.step(kActTurnLeft);
  EXPECT_TRUE(out.done);
  EXPECT_TRUE(out.truncated);
  EXPECT_EQ(out.info.outcome, Outcome::kStepLimit);
  EXPECT_FALSE(out.info.success);
  EXPECT_EQ(out.info.episode_steps, 5);
  EXPECT_FLOAT_EQ(out.reward, -0.01f);
}

TEST(Env3D, EveryEpisodeHasAWitnessFromWhichChoosePicksTheTarget) {
  for (const char* furniture : {"shelf", "cabinet", "table"}) {
    Env3DConfig c = config(furniture, 10);
    c.scene.width = c.scene.height = 64;
    Env3D env(c);
    const int thr = c.visible_pixel_threshold();
    for (uint64_t seed = 0; seed < 12; ++seed) {
      env.reset(seed);
      const Witness3D& w = env.witness();
      AgentPose3 pose;
      pose.position = w.position;
      pose.yaw = static_cast<float>(w.yaw_deg * kPi / 180.0);
      EXPECT_TRUE(env.collision_free(w.position)) << furniture << " seed " << seed;
      EXPECT_TRUE(std::isfinite(w.distance)) << furniture << " seed " << seed;
      EXPECT_GE(w.candidates, 1);
      EXPECT_EQ(env.pixels_from(pose, env.scene().target_id), w.target_pixels);
      EXPECT_GE(w.target_pixels, 2 * thr) << furniture << " seed " << seed;
      EXPECT_EQ(env.choice_from(pose), env.scene().target_id) << furniture << " seed " << seed;
      // Within choose range of the target, and reachable: the goal field is finite there.
      EXPECT_LE(footprint_distance(w.position, env.world().body(env.scene().target_id).aabb), c.choose_radius);
      EXPECT_TRUE(std::isfinite(env.nav_grid().distance_at(env.goal_field(), w.position[0], w.position[1])));
    }
  }
}

TEST(Env3D, UnsolvableScenesAreRedrawnAndCounted) {
  // Cabinets at 64 x 64 with 10 distractors often hide the target deep in a
  // low cavity: some seed among the first few needs a redraw for that.
  Env3DConfig c = config("cabinet", 10);
  c.scene.width = c.scene.height = 64;
  Env3D env(c);
  int redrawn = 0;
  for (uint64_t seed = 0; seed < 40 && redrawn == 0; ++seed) {
    env.reset(seed);
    const Scene3D& sc = env.scene();
    ASSERT_EQ(sc.rejections.size(), static_cast<size_t>(sc.attempts - 1));
    const auto first = std::find_if(sc.rejections.begin(), sc.rejections.end(),
                                    [](const std::string& r) { return r.rfind("unsolvable", 0) == 0; });
    if (first == sc.rejections.end()) continue;
    ++redrawn;
    // Without the task's check the generator keeps that draw: the same stream, one check fewer.
    const Scene3D raw = generate_scene_3d(c.scene, shared_default_catalog(), seed);
    EXPECT_EQ(raw.attempts, static_cast<int>(first - sc.rejections.begin()) + 1) << "seed " << seed;
    EXPECT_GT(sc.attempts, raw.attempts);
  }
  EXPECT_GT(redrawn, 0) << "no seed needed a solvability redraw";
}

TEST(Env3D, ResetGivesUpNamingTheCauseWhenNoSceneIsSolvable) {
  Env3DConfig c = config("shelf", 0);
  c.scene.width = c.scene.height = 32;
  c.scene.max_attempts = 2;
  c.min_visible_pixels = 1 << 20;  // more pixels than any image has: never visible
  Env3D env(c);
  try {
    env.reset(3);
    FAIL() << "reset returned an unsolvable episode";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("unsolvable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 attempts"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.step(kActForward), std::logic_error);
}

TEST(Env3D, SameSeedGivesBitwiseIdenticalObservations) {
  Env3D a(config()), b(config());
  a.reset(13);
  b.reset(13);
  EXPECT_TRUE(same_bits(a.observation(), b.observation()));
  for (int act : {kActForward, kActTurnLeft, kActForward, kActTurnRight, kActTurnRight, kActForward}) {
    const StepOutput oa = a.step(act), ob = b.step(act);
    EXPECT_EQ(oa.reward, ob.reward);
    EXPECT_TRUE(same_bits(a.observation(), b.observation()));
  }
  // A reset to the same seed repeats the first observation exactly.
  Env3D c(config());
  const Observation first = c.reset(13);
  c.step(kActForward);
  c.reset(13);
  EXPECT_TRUE(same_bits(first, c.observation()));
}

// Every observation and output of a batch stepped with a fixed action pattern.
struct BatchTrace {
  std::vector<Observation> obs;
  std::vector<float> rewards;
  std::vector<int> done;
};

BatchTrace run_batch(int threads) {
  const EnvFactory make = [](int) { return std::make_unique<Env3D>(config()); };
  BatchedEnv batch(3, make, 77, threads);
  batch.reset();
  BatchTrace t;
  for (int step = 0; step < 12; ++step) {
    std::vector<int> actions(3);
    for (int i = 0; i < 3; ++i) actions[static_cast<size_t>(i)] = (step + i) % 5 == 4 ? kActChoose : (step + i) % 3;
    const auto& out = batch.step(actions);
    for (int i = 0; i < 3; ++i) {
      t.obs.push_back(batch.observation(i));
      t.rewards.push_back(out[static_cast<size_t>(i)].reward);
      t.done.push_back(out[static_cast<size_t>(i)].done);
    }
  }
  return t;
}

TEST(Env3D, BatchedEnvIsBitwiseIdenticalOnOneAndTwoThreads) {
  const BatchTrace one = run_batch(1), two = run_batch(2);
  ASSERT_EQ(one.obs.size(), two.obs.size());
  int dones = 0;
  for (size_t k = 0; k < one.obs.size(); ++k) {
    EXPECT_TRUE(same_bits(one.obs[k], two.obs[k])) << "observation " << k;
    EXPECT_EQ(one.rewards[k], two.rewards[k]) << k;
    EXPECT_EQ(one.done[k], two.done[k]) << k;
    dones += one.done[k];
  }
  EXPECT_GT(dones, 0);  // the auto-reset path ran too
}

TEST(Env3D, CurriculumStartsNearTheTargetFacingIt) {
  Env3DConfig cfg = config();
  cfg.curriculum_start_prob = 0.5f;
  cfg.curriculum_start_distance = 0.4f;
  Env3D env(cfg), same(cfg), plain(config());
  int near = 0, standard = 0, in_reach = 0, chose_right = 0;
  for (uint64_t seed = 0; seed < 24; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Observation& o = env.reset(seed);
    same.reset(seed);
    EXPECT_TRUE(same_bits(o, same.observation())) << "the draw comes from the seed";
    plain.reset(seed);
    const Vec3f p = env.agent().position;
    if (p[0] == 0.f && p[1] == 0.f && env.yaw_deg() == 0.0) {
      ++standard;
      EXPECT_TRUE(same_bits(o, plain.observation())) << "a standard start is the plain env's";
      continue;
    }
    ++near;
    EXPECT_LE(env.goal_distance(), 0.4f + 1e-4f);
    EXPECT_TRUE(env.collision_free(p));
    EXPECT_DOUBLE_EQ(env.shortest_path(), env.goal_distance()) << "SPL counts from the actual start";
    // Facing the target: the nearest heading on the 15-degree lattice.
    const Vec3f tc = env.world().body(env.scene().target_id).aabb.centre();
    const double to_target = std::atan2(tc[1] - p[1], tc[0] - p[0]) * 180.0 / kPi;
    double off = std::fmod(to_target - env.yaw_deg() + 540.0, 360.0) - 180.0;
    EXPECT_LE(std::abs(off), 7.5 + 1e-9);
    EXPECT_DOUBLE_EQ(std::fmod(env.yaw_deg() + 360.0, 15.0), 0.0);
    const bool in_region = env.goal_distance() == 0.f;
    in_reach += in_region;
    const bool success = env.step(kActChoose).info.success;
    chose_right += success;
    if (success) {
      EXPECT_TRUE(in_region);
    }
  }
  EXPECT_GE(near, 6);
  EXPECT_GE(standard, 6);
  std::printf("[ starts   ] %d near (%d in the choose region, %d chose the target at once), %d standard\n", near,
              in_reach, chose_right, standard);
  EXPECT_GE(chose_right, in_reach / 2) << "most starts in the choose region see the target";
  cfg.curriculum_start_prob = 1.5f;
  EXPECT_THROW(Env3D{cfg}, std::invalid_argument);
  cfg.curriculum_start_prob = 1;
  cfg.curriculum_start_distance = -1;
  EXPECT_THROW(Env3D{cfg}, std::invalid_argument);
}

// Seeds of one run share the scene generated from the run's first seed, and
// each episode is still a function of its own seed: an env that reached seed
// s through its run sees what a fresh env reset to s sees.
TEST(Env3D, EpisodesOfARunShareOneSceneAndStayFunctionsOfTheirSeed) {
  Env3DConfig cfg = config();
  cfg.curriculum_start_prob = 0.5f;
  cfg.episodes_per_scene = 4;
  Env3D walker(cfg);
  Env3DConfig single = cfg;
  single.episodes_per_scene = 1;
  Env3D first_of_run(single);
  int curriculum = 0, standard = 0;
  for (uint64_t seed = 40; seed < 48; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    walker.reset(seed);
    Env3D fresh(cfg);
    fresh.reset(seed);
    EXPECT_TRUE(same_bits(walker.observation(), fresh.observation()));
    EXPECT_EQ(walker.scene_seed(), seed - seed % 4);
    const Vec3f start = walker.agent().position;
    for (int act : {kActTurnLeft, kActForward, kActTurnRight}) {
      EXPECT_EQ(walker.step(act).reward, fresh.step(act).reward);
      EXPECT_TRUE(same_bits(walker.observation(), fresh.observation()));
    }
    // The run's scene is the one its first seed generates alone...
    first_of_run.reset(walker.scene_seed());
    ASSERT_EQ(walker.world().num_bodies(), first_of_run.world().num_bodies());
    for (int id = 1; id <= walker.world().num_bodies(); ++id)
      EXPECT_EQ(walker.world().body(id).aabb.min, first_of_run.world().body(id).aabb.min) << "body " << id;
    EXPECT_EQ(walker.witness().position, first_of_run.witness().position);
    // ...and each episode draws its own start from its seed.
    (start[0] == 0.f && start[1] == 0.f) ? ++standard : ++curriculum;
  }
  EXPECT_GE(curriculum, 1);
  EXPECT_GE(standard, 1);
  cfg.episodes_per_scene = 0;
  EXPECT_THROW(Env3D{cfg}, std::invalid_argument);
}

// A batch hands out seeds in runs of episodes_per_scene K (aligned,
// consecutive), K runs round-robin so that K episodes in a row see K scenes;
// the same on one and two threads, and a restored batch goes on as before.
TEST(Env3D, BatchedEnvInterleavesSeedRunsOfEpisodesPerScene) {
  Env3DConfig cfg = config();
  cfg.episodes_per_scene = 3;
  cfg.max_episode_steps = 2;
  const EnvFactory make = [&](int) { return std::make_unique<Env3D>(cfg); };
  const auto seeds_of = [&](int threads, int steps, const BatchedEnvState* from) {
    BatchedEnv batch(2, make, 5, threads);
    if (from) batch.restore(*from);
    else batch.reset();
    std::vector<std::vector<uint64_t>> seeds(2);
    for (int i = 0; i < 2; ++i) seeds[static_cast<size_t>(i)].push_back(batch.episode_seed(i));
    for (int k = 0; k < steps; ++k) {
      batch.step(std::vector<int>(2, kActTurnLeft));
      for (int i = 0; i < 2; ++i)
        if (batch.output(i).done) seeds[static_cast<size_t>(i)].push_back(batch.episode_seed(i));
    }
    return seeds;
  };
  const auto one = seeds_of(1, 18, nullptr), two = seeds_of(2, 18, nullptr);
  EXPECT_EQ(one, two);
  for (const auto& s : one) {
    ASSERT_EQ(s.size(), 10u);  // an episode every 2 steps
    std::set<uint64_t> scenes;
    for (size_t j = 0; j < s.size(); ++j) {
      scenes.insert(s[j] - s[j] % 3);
      if (j < 3 || j == 9) EXPECT_EQ(s[j] % 3, 0u) << "episode " << j << " starts a run";
      else EXPECT_EQ(s[j], s[j - 3] + 1) << "episode " << j << " goes on with the run 3 episodes back";
    }
    EXPECT_EQ(scenes.size(), 4u);
  }
  // Restored after 4 steps (episode 2 in play), the batch goes on exactly as
  // the uninterrupted one.
  BatchedEnv mid(2, make, 5, 1);
  mid.reset();
  for (int k = 0; k < 4; ++k) mid.step(std::vector<int>(2, kActTurnLeft));
  const BatchedEnvState st = mid.state();
  const auto rest = seeds_of(1, 14, &st);
  for (int i = 0; i < 2; ++i) {
    const std::vector<uint64_t> tail(one[static_cast<size_t>(i)].begin() + 2, one[static_cast<size_t>(i)].end());
    EXPECT_EQ(rest[static_cast<size_t>(i)], tail);
  }
  BatchedEnvState bad = st;
  bad.next_run[1] = 3;
  EXPECT_THROW(mid.restore(bad), std::invalid_argument);
}

// With runs interleaved the env keeps the scenes it will come back to: a
// scene revisited later in its run is the one it generated, and an episode
// is what a fresh env makes of its seed.
TEST(Env3D, ScenesComeBackFromTheEnvsKeepingIntact) {
  Env3DConfig cfg = config();
  cfg.episodes_per_scene = 2;
  Env3D env(cfg);
  for (uint64_t seed : {10, 20, 11, 21, 30, 31}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    env.reset(seed);
    Env3D fresh(cfg);
    fresh.reset(seed);
    EXPECT_TRUE(same_bits(env.observation(), fresh.observation()));
    EXPECT_EQ(env.witness().position, fresh.witness().position);
    EXPECT_EQ(env.goal_field(), fresh.goal_field());
    EXPECT_EQ(env.step(kActForward).reward, fresh.step(kActForward).reward);
  }
  EXPECT_EQ(env.scenes_generated(), 3) << "scenes 10, 20 and 30, each once";
}

TEST(Env3D, StepAfterDoneOrBeforeResetThrowsLogicError) {
  Env3D env(config());
  EXPECT_THROW(env.step(kActForward), std::logic_error);
  env.reset(14);
  EXPECT_TRUE(env.step(kActChoose).done);
  EXPECT_TRUE(env.done());
  EXPECT_THROW(env.step(kActForward), std::logic_error);
  EXPECT_THROW(env.set_agent_pose(AgentPose3{}), std::logic_error);
}

TEST(Env3D, BadActionsThrowInvalidArgument) {
  Env3D env(config());
  env.reset(15);
  EXPECT_THROW(env.step(-1), std::invalid_argument);
  EXPECT_THROW(env.step(4), std::invalid_argument);
  EXPECT_FALSE(env.done());  // a rejected action changes nothing
  EXPECT_EQ(env.episode_steps(), 0);
  AgentPose3 inside_shelf;
  inside_shelf.position = env.world().body(env.scene().left_furniture_id).aabb.centre();
  EXPECT_THROW(env.set_agent_pose(inside_shelf), std::invalid_argument);
}

}  // namespace
}  // namespace relnav
