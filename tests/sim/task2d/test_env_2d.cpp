#include "sim/task2d/env_2d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "sim/io/episode_io_2d.h"
#include "sim/task2d/render_2d.h"

namespace relnav {
namespace {

Env2DConfig with_distractors(int lo, int hi, int types = 1) {
  Env2DConfig cfg;
  cfg.min_distractors = lo;
  cfg.max_distractors = hi;
  cfg.dummy_types = parse_dummy_types(std::to_string(types));
  return cfg;
}

TEST(Env2D, SameSeedGivesBitwiseIdenticalObservations) {
  Env2D a(with_distractors(0, 75, 6)), b(with_distractors(0, 75, 6));
  for (uint64_t seed : {0ull, 1ull, 99ull, 123456789ull}) {
    const Observation oa = a.reset(seed);
    const Observation& ob = b.reset(seed);
    EXPECT_TRUE(oa.rgb == ob.rgb);
    EXPECT_TRUE(oa.graph == ob.graph);
    EXPECT_EQ(oa.goal.text, ob.goal.text);
  }
  const Observation first = a.reset(5);
  a.reset(6);
  EXPECT_TRUE(a.reset(5).rgb == first.rgb) << "reset must not depend on history";
  EXPECT_FALSE(a.reset(6).rgb == first.rgb);
}

// Relation of the circle on `side` to the plane on `side`, read from the graph.
EdgeType graph_relation(const SceneGraph& g, int circle_node, int plane_node) {
  for (const Edge& e : g.edges)
    if (e.src == circle_node && e.dst == plane_node) return e.type;
  return EdgeType::kContains;  // none
}

TEST(Env2D, FramesDrawnIntoACallersBufferEqualItsOwn) {
  const Env2DConfig cfg = with_distractors(0, 75, 6);
  Env2D own(cfg), drawn(cfg);
  const size_t bytes = static_cast<size_t>(cfg.width) * static_cast<size_t>(cfg.height) * 3;
  std::vector<uint8_t> target(bytes + 2, 7);  // a guard byte each side
  ASSERT_TRUE(drawn.set_rgb_target(target.data() + 1));
  for (uint64_t seed : {0ull, 5ull, 77ull}) {
    const Observation& o = own.reset(seed);
    const Observation& d = drawn.reset(seed);
    EXPECT_TRUE(d.rgb.empty());
    EXPECT_TRUE(std::equal(o.rgb.data.begin(), o.rgb.data.end(), target.begin() + 1)) << "seed " << seed;
    EXPECT_TRUE(d.graph == o.graph);
    drawn.step(0);
    EXPECT_TRUE(std::equal(o.rgb.data.begin(), o.rgb.data.end(), target.begin() + 1)) << "a step redrew seed " << seed;
  }
  EXPECT_EQ(target.front(), 7);
  EXPECT_EQ(target.back(), 7);
  ASSERT_TRUE(drawn.set_rgb_target(nullptr));
  EXPECT_TRUE(drawn.reset(5).rgb == own.reset(5).rgb);
}

TEST(Env2D, DrawingIntoAWronglySizedBufferIsRefused) {
  Scene2D sc;
  sc.width = 32;
  sc.height = 16;
  std::vector<uint8_t> px(32 * 32 * 3);
  EXPECT_THROW(render_scene_2d(sc, ImageSpan<uint8_t>{px.data(), 32, 32, 3}), std::invalid_argument);
  EXPECT_THROW(render_scene_2d(sc, ImageSpan<uint8_t>{px.data(), 16, 32, 4}), std::invalid_argument);
  EXPECT_THROW(render_scene_2d(sc, ImageSpan<uint8_t>{nullptr, 16, 32, 3}), std::invalid_argument);
  EXPECT_NO_THROW(render_scene_2d(sc, ImageSpan<uint8_t>{px.data(), 16, 32, 3}));
}

TEST(Env2D, ExactlyOneSideSatisfiesEachGoal) {
  Env2D env(with_distractors(0, 75, 6));
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    const Observation& obs = env.reset(seed);
    // Nodes: 0 room, 1/2 planes left/right, 3/4 circles left/right.
    const EdgeType left = graph_relation(obs.graph, 3, 1);
    const EdgeType right = graph_relation(obs.graph, 4, 2);
    std::set<EdgeType> rel{left, right};
    ASSERT_EQ(rel, (std::set<EdgeType>{EdgeType::kAbove, EdgeType::kBelow})) << "seed " << seed;
    // Neither circle relates to the other half's plane.
    EXPECT_EQ(graph_relation(obs.graph, 3, 2), EdgeType::kContains);
    EXPECT_EQ(graph_relation(obs.graph, 4, 1), EdgeType::kContains);
    const int correct = env.scene().correct_action();
    EXPECT_EQ(correct == 0 ? left : right, obs.goal.relation);
  }
}

TEST(Env2D, GoalsAndSidesAreBalanced) {
  Env2D env(with_distractors(0, 0));
  int above_goals = 0, left_correct = 0;
  constexpr int kN = 4000;
  for (uint64_t seed = 0; seed < kN; ++seed) {
    const Observation& obs = env.reset(seed);
    above_goals += obs.goal.relation == EdgeType::kAbove;
    left_correct += env.scene().correct_action() == 0;
  }
  // 4 standard deviations of a fair coin over 4000 flips is ~126.
  EXPECT_NEAR(above_goals, kN / 2, 130);
  EXPECT_NEAR(left_correct, kN / 2, 130);
}

TEST(Env2D, GraphsStayWithinTheSpecBounds) {
  const Env2DConfig cfg = with_distractors(0, 30, 3);
  Env2D env(cfg);
  int most_nodes = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    const SceneGraph& g = env.reset(seed).graph;
    ASSERT_LE(g.num_nodes(), env.spec().max_nodes);
    ASSERT_LE(g.num_edges(), env.spec().max_edges);
    most_nodes = std::max(most_nodes, g.num_nodes());
  }
  EXPECT_EQ(most_nodes, env.spec().max_nodes);  // the bound is tight
}

TEST(Env2D, DistractorCountsAreUniformOverTheRange) {
  Env2D env(with_distractors(0, 75, 3));
  constexpr int kBins = 76, kPerBin = 200;
  std::vector<int> count(kBins);
  for (uint64_t seed = 0; seed < kBins * kPerBin; ++seed) {
    env.reset(seed);
    const int n = env.scene().num_distractors();
    ASSERT_GE(n, 0);
    ASSERT_LE(n, 75);
    ++count[static_cast<size_t>(n)];
    ASSERT_EQ(env.observation().graph.num_nodes(), 5 + n);
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - kPerBin) * (c - kPerBin) / static_cast<double>(kPerBin);
  EXPECT_GT(count.front(), 0);
  EXPECT_GT(count.back(), 0);
  EXPECT_LT(chi2, 118.6);  // p = 0.001 for 75 degrees of freedom
}

TEST(Env2D, FixedCountAndDummyTypesAreHonoured) {
  Env2DConfig cfg = with_distractors(12, 12);
  cfg.dummy_types = parse_dummy_types("star,cross");
  Env2D env(cfg);
  std::set<int> cats;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env.reset(seed);
    EXPECT_EQ(env.scene().num_distractors(), 12);
    for (size_t i = 4; i < env.scene().shapes.size(); ++i) cats.insert(env.scene().shapes[i].category);
  }
  EXPECT_EQ(cats, (std::set<int>{kCatStar, kCatCross}));
}

// An independent statement of the documented rule, used to check the graph.
int expected_relation(const Shape2D& o, const Shape2D& p) {
  const float overlap = std::min(o.box.x1, p.box.x1) - std::max(o.box.x0, p.box.x0);
  if (overlap <= 0) return -1;
  const float cy = 0.5f * (o.box.y0 + o.box.y1);
  if (cy < p.box.y0) return static_cast<int>(EdgeType::kAbove);
  if (cy > p.box.y1) return static_cast<int>(EdgeType::kBelow);
  return -1;
}

TEST(Env2D, GraphRelationsMatchTheShapesIncludingDistractors) {
  Env2D env(with_distractors(40, 75, 6));
  int distractor_relations = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const Observation& obs = env.reset(seed);
    const auto& shapes = env.scene().shapes;
    std::set<std::tuple<int, int, int>> expected, actual;
    for (size_t o = 0; o < shapes.size(); ++o)
      for (size_t p = 0; p < shapes.size(); ++p) {
        if (shapes[o].category == kCatRectangle || shapes[p].category != kCatRectangle) continue;
        const int r = expected_relation(shapes[o], shapes[p]);
        if (r >= 0) expected.insert({static_cast<int>(o) + 1, static_cast<int>(p) + 1, r});
        distractor_relations += (r >= 0 && o >= 4);
      }
    int contains = 0;
    for (const Edge& e : obs.graph.edges) {
      if (e.type == EdgeType::kContains) {
        EXPECT_EQ(e.src, 0);
        ++contains;
      } else {
        actual.insert({e.src, e.dst, static_cast<int>(e.type)});
      }
    }
    EXPECT_EQ(contains, obs.graph.num_nodes() - 1);
    ASSERT_EQ(expected, actual) << "seed " << seed;
    // Node features are the shapes' normalised centres and sizes.
    for (size_t i = 0; i < shapes.size(); ++i) {
      const Node& n = obs.graph.nodes[i + 1];
      EXPECT_FLOAT_EQ(n.position[0], shapes[i].cx / 128.f);
      EXPECT_FLOAT_EQ(n.position[1], shapes[i].cy / 128.f);
      EXPECT_EQ(n.category, shapes[i].category);
    }
  }
  EXPECT_GT(distractor_relations, 100) << "distractors should relate to planes too";
}

bool has_colour(const ImageU8& img, int x, int y, const std::array<uint8_t, 3>& c) {
  const uint8_t* p = img.at(y, x);
  return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

// A later-drawn shape whose box, widened by its anti-aliased fringe, covers
// pixel (x, y) may tint it.
bool occluded(const Scene2D& sc, size_t i, int x, int y) {
  constexpr float kFringe = 2.f;  // OpenCV's AA filter tints up to ~2 px past an edge
  for (size_t j = i + 1; j < sc.shapes.size(); ++j) {
    const Box2& b = sc.shapes[j].box;
    if (x >= b.x0 - kFringe && x <= b.x1 + kFringe && y >= b.y0 - kFringe && y <= b.y1 + kFringe)
      return true;
  }
  return false;
}

TEST(Env2D, UnoccludedShapeCentresHaveTheirColour) {
  Env2D env(with_distractors(0, 75, 6));
  int checked = 0;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    env.reset(seed);
    const Scene2D& sc = env.scene();
    const ImageU8& img = env.observation().rgb;
    for (size_t i = 0; i < sc.shapes.size(); ++i) {
      const Shape2D& s = sc.shapes[i];
      const int x = static_cast<int>(std::lround(s.cx)), y = static_cast<int>(std::lround(s.cy));
      if (x < 0 || y < 0 || x >= sc.width || y >= sc.height || occluded(sc, i, x, y)) continue;
      ASSERT_TRUE(has_colour(img, x, y, category_colour_2d(s.category)))
          << "seed " << seed << " shape " << i << " category " << s.category << " pixel "
          << int(img.at(y, x)[0]) << "," << int(img.at(y, x)[1]) << "," << int(img.at(y, x)[2]);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

// The attention pictures recolour shapes: each unoccluded centre takes its own
// colour, the background the given one, and a wrong colour count is refused.
TEST(Env2D, ShapesCanBeDrawnInGivenColours) {
  Env2D env(with_distractors(10, 10, 3));
  env.reset(5);
  const Scene2D& sc = env.scene();
  std::vector<std::array<uint8_t, 3>> colours(sc.shapes.size());
  for (size_t i = 0; i < colours.size(); ++i) colours[i] = {static_cast<uint8_t>(10 * i), 7, 200};
  ImageU8 img;
  render_scene_2d(sc, &colours, {1, 2, 3}, &img);
  int background = 0;
  for (int y = 0; y < sc.height; y += 4)
    for (int x = 0; x < sc.width; x += 4) {
      bool covered = false;
      for (const Shape2D& sh : sc.shapes)
        covered |= x >= sh.box.x0 - 2 && x <= sh.box.x1 + 2 && y >= sh.box.y0 - 2 && y <= sh.box.y1 + 2;
      if (covered) continue;
      EXPECT_TRUE(has_colour(img, x, y, {1, 2, 3})) << x << "," << y;
      ++background;
    }
  EXPECT_GT(background, 100);
  int checked = 0;
  for (size_t i = 0; i < sc.shapes.size(); ++i) {
    const int x = static_cast<int>(std::lround(sc.shapes[i].cx)), y = static_cast<int>(std::lround(sc.shapes[i].cy));
    if (x < 0 || y < 0 || x >= sc.width || y >= sc.height || occluded(sc, i, x, y)) continue;
    EXPECT_TRUE(has_colour(img, x, y, colours[i])) << "shape " << i;
    ++checked;
  }
  EXPECT_GE(checked, 4);
  colours.pop_back();
  EXPECT_THROW(render_scene_2d(sc, &colours, {0, 0, 0}, &img), std::invalid_argument);
}

TEST(Env2D, DrawnPixelsAgreeWithTheRelation) {
  // Without distractors, scan the pixels: in each half the circle's rows lie
  // wholly above or wholly below the plane's rows, as the graph says.
  Env2D env(with_distractors(0, 0));
  const auto red = category_colour_2d(kCatCircle), blue = category_colour_2d(kCatRectangle);
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const Observation& obs = env.reset(seed);
    for (int side = 0; side < 2; ++side) {
      int c0 = 1 << 20, c1 = -1, p0 = 1 << 20, p1 = -1;
      for (int y = 0; y < 128; ++y)
        for (int x = side * 64; x < side * 64 + 64; ++x) {
          if (has_colour(obs.rgb, x, y, red)) c0 = std::min(c0, y), c1 = std::max(c1, y);
          if (has_colour(obs.rgb, x, y, blue)) p0 = std::min(p0, y), p1 = std::max(p1, y);
        }
      ASSERT_GE(c1, 0);
      ASSERT_GE(p1, 0);
      const EdgeType rel = graph_relation(obs.graph, 3 + side, 1 + side);
      if (rel == EdgeType::kAbove)
        EXPECT_LT(c1, p0) << "seed " << seed;
      else
        EXPECT_GT(c0, p1) << "seed " << seed;
    }
  }
}

TEST(Env2D, GraphOnlyOracleIsPerfect) {
  Env2D env(with_distractors(0, 75, 6));
  int wins = 0;
  constexpr int kN = 10000;
  for (uint64_t seed = 0; seed < kN; ++seed) {
    const Observation& obs = env.reset(seed);
    // The circle standing in the goal relation to a plane; its x says the side.
    int choice = -1;
    for (const Edge& e : obs.graph.edges) {
      const Node& src = obs.graph.nodes[static_cast<size_t>(e.src)];
      const Node& dst = obs.graph.nodes[static_cast<size_t>(e.dst)];
      if (e.type == obs.goal.relation && src.category == obs.goal.target_category &&
          dst.category == obs.goal.reference_category)
        choice = src.position[0] < 0.5f ? 0 : 1;
    }
    ASSERT_GE(choice, 0) << "seed " << seed;
    wins += env.step(choice).reward == 1.f;
  }
  EXPECT_EQ(wins, kN);
}

TEST(Env2D, EpisodeJsonOnlyOracleIsPerfect) {
  Env2D env(with_distractors(0, 75, 6));
  int wins = 0;
  constexpr int kN = 10000;
  for (uint64_t seed = 0; seed < kN; ++seed) {
    env.reset(seed);
    const nlohmann::json ep = nlohmann::json::parse(episode_2d_json(env, seed).dump());
    // Per side: is the circle's centre above its rectangle's top edge?
    double circle_y[2] = {0, 0}, rect_top[2] = {0, 0};
    for (const auto& s : ep["shapes"]) {
      const std::string side = s["side"];
      if (side == "none") continue;
      const int k = side == "left" ? 0 : 1;
      if (s["category"] == "circle") circle_y[k] = s["center"][1];
      if (s["category"] == "rectangle") rect_top[k] = s["bbox"][1];
    }
    const bool want_above = ep["goal"]["relation"] == "above";
    const bool left_above = circle_y[0] < rect_top[0];
    const int choice = (want_above == left_above) ? 0 : 1;
    EXPECT_EQ(choice, ep["correct_action"].get<int>());
    wins += env.step(choice).reward == 1.f;
  }
  EXPECT_EQ(wins, kN);
}

TEST(Env2D, StepContract) {
  Env2D env(with_distractors(0, 0));
  EXPECT_THROW(env.step(0), std::logic_error);
  env.reset(1);
  EXPECT_THROW(env.step(2), std::invalid_argument);
  EXPECT_THROW(env.step(-1), std::invalid_argument);
  const StepOutput out = env.step(env.scene().correct_action());
  EXPECT_TRUE(out.done);
  EXPECT_EQ(out.reward, 1.f);
  EXPECT_TRUE(out.info.success);
  EXPECT_THROW(env.step(0), std::logic_error);
  env.reset(1);
  EXPECT_EQ(env.step(1 - env.scene().correct_action()).reward, 0.f);
}

TEST(Env2D, OtherImageSizesWork) {
  Env2DConfig cfg = with_distractors(0, 10);
  cfg.width = 160;
  cfg.height = 96;
  Env2D env(cfg);
  const Observation& obs = env.reset(3);
  EXPECT_EQ(obs.rgb.width, 160);
  EXPECT_EQ(obs.rgb.height, 96);
  EXPECT_EQ(env.spec().width, 160);
}

TEST(Env2DConfig, RejectsBadSettings) {
  EXPECT_THROW(parse_dummy_types("0"), std::invalid_argument);
  EXPECT_THROW(parse_dummy_types("7"), std::invalid_argument);
  EXPECT_THROW(parse_dummy_types("triangle,blob"), std::invalid_argument);
  EXPECT_THROW(parse_dummy_types("circle"), std::invalid_argument);
  EXPECT_EQ(parse_dummy_types("2"), (std::vector<int>{kCatTriangle, kCatDiamond}));
  Env2DConfig cfg;
  cfg.min_distractors = 3;
  cfg.max_distractors = 1;
  EXPECT_THROW(Env2D{cfg}, std::invalid_argument);
  cfg = {};
  cfg.width = 8;
  EXPECT_THROW(Env2D{cfg}, std::invalid_argument);
}

}  // namespace
}  // namespace relnav
