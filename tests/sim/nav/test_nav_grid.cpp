#include "sim/nav/nav_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace relnav {
namespace {

constexpr Rect2 kRoom{-3.f, -3.f, 3.f, 3.f};

TEST(NavGrid, OpenRoomDistancesAreCloseToStraightLines) {
  const NavGrid g(kRoom, {}, {0.05f, 0.2f});
  EXPECT_EQ(g.width(), 120);
  EXPECT_EQ(g.height(), 120);
  const auto field = g.distance_field(2.f, 0.5f, 0.f + 0.04f);
  for (const auto& [x, y] : std::vector<std::pair<float, float>>{{-2.f, 0.5f}, {-2.f, -2.f}, {0.f, 2.5f}}) {
    const float straight = std::hypot(x - 2.f, y - 0.5f);
    const float d = g.distance_at(field, x, y);
    // 8-connected paths are at most 8% longer than straight lines, never shorter
    // (up to the cell the goal and the start round to).
    EXPECT_GE(d, straight - 0.1f) << x << "," << y;
    EXPECT_LE(d, straight * 1.083f + 0.1f) << x << "," << y;
  }
}

TEST(NavGrid, ObstaclesGrowByTheAgentRadiusAndTheRoomShrinks) {
  const NavGrid g(kRoom, {{0.f, 0.f, 1.f, 1.f}}, {0.05f, 0.2f});
  EXPECT_FALSE(g.free_at(0.5f, 0.5f));
  EXPECT_FALSE(g.free_at(1.15f, 0.5f));  // within 0.2 m of the box
  EXPECT_TRUE(g.free_at(1.25f, 0.5f));
  EXPECT_FALSE(g.free_at(1.1f, 1.1f));  // cell centre (1.125, 1.125): 0.18 m from the corner
  EXPECT_TRUE(g.free_at(1.2f, 1.2f));   // cell centre (1.225, 1.225): 0.32 m
  EXPECT_FALSE(g.free_at(2.9f, 0.f));  // the agent would stick into the wall
  EXPECT_FALSE(g.free_at(5.f, 0.f));   // outside the room
}

// A wall across the room with a gap at one end: the way round is long.
TEST(NavGrid, PathsGoAroundWalls) {
  const NavGrid g(kRoom, {{-3.f, -0.1f, 2.f, 0.1f}}, {0.05f, 0.2f});
  const auto field = g.distance_field(0.f, 1.f, 0.05f);
  const float d = g.distance_at(field, 0.f, -1.f);
  // Out to the wall's end (x = 2) and back in: longer than the two straight
  // lines to its tip, shorter than going round a 0.3 m margin by the grid.
  EXPECT_GT(d, 2.f * std::hypot(2.f, 0.9f));
  EXPECT_LT(d, 2.f * std::hypot(2.3f, 1.f) * 1.083f + 0.2f);
  // Closing the gap makes the far side unreachable.
  const NavGrid closed(kRoom, {{-3.f, -0.1f, 3.f, 0.1f}}, {0.05f, 0.2f});
  EXPECT_TRUE(std::isinf(closed.distance_at(closed.distance_field(0.f, 1.f, 0.05f), 0.f, -1.f)));
}

TEST(NavGrid, GoalRadiusCountsEveryCellWithinIt) {
  const NavGrid g(kRoom, {}, {0.05f, 0.f});
  const auto field = g.distance_field(0.f, 0.f, 1.f);
  EXPECT_EQ(g.distance_at(field, 0.7f, 0.f), 0.f);
  EXPECT_NEAR(g.distance_at(field, 2.f, 0.f), 1.f, 0.06f);
}

TEST(NavGrid, PointInsideAnObstacleReadsItsFreeNeighbour) {
  const NavGrid g(kRoom, {{0.f, 0.f, 1.f, 1.f}}, {0.05f, 0.f});
  const auto field = g.distance_field(-2.f, 0.5f, 0.05f);
  EXPECT_FALSE(std::isinf(g.distance_at(field, 0.01f, 0.5f)));
  EXPECT_TRUE(std::isinf(g.distance_at(field, 0.5f, 0.5f)));
}

TEST(NavGrid, ReachableFromIsWhereTheDistanceFieldIsFinite) {
  // A wall across the room, with and without a gap: the far side is cut off,
  // then joined; the fill agrees with the Dijkstra field cell by cell.
  for (float gap : {0.f, 0.6f}) {
    const std::vector<Rect2> walls = {{-0.1f, -2.f, 0.1f, 2.f - gap}, {1.f, 0.5f, 1.4f, 0.9f}};
    NavGrid g({-2.f, -2.f, 2.f, 2.f}, walls, NavGridConfig{0.05f, 0.2f});
    const std::vector<float> reach = g.reachable_from(-1.f, 0.f);
    const std::vector<float> dist = g.distance_field(-1.f, 0.f, g.cell());  // at least one source cell
    ASSERT_EQ(reach.size(), dist.size());
    for (size_t k = 0; k < reach.size(); ++k) EXPECT_EQ(reach[k] == 0.f, std::isfinite(dist[k])) << k;
    EXPECT_EQ(g.distance_at(reach, 1.5f, 0.f) == 0.f, gap > 0) << gap;
    EXPECT_EQ(g.distance_at(reach, -1.5f, 1.f), 0.f);
  }
}

// The field is the one fixed point of "a cell's distance is the least of its
// neighbours' plus the step" (0 in the goal region, diagonal steps only past
// two free side cells): plain Bellman-Ford sweeps to convergence must give the
// same floats, bit for bit, in a room with furniture.
TEST(NavGrid, DistanceFieldIsTheBellmanFordFixedPoint) {
  const std::vector<Rect2> furniture = {{-1.f, -1.f, 0.2f, -0.4f}, {0.5f, 0.3f, 1.1f, 2.2f}, {-2.5f, 1.f, -1.6f, 1.3f}};
  const NavGrid g(kRoom, furniture, {0.05f, 0.2f});
  const float gx = 1.6f, gy = -1.9f, radius = 0.5f;
  const std::vector<float> field = g.distance_field(gx, gy, radius);
  const int w = g.width(), h = g.height();
  const auto at = [w](int cx, int cy) { return static_cast<size_t>(cy) * w + cx; };
  std::vector<float> ref(field.size(), std::numeric_limits<float>::infinity());
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      const auto [x, y] = g.cell_centre(cx, cy);
      if (g.free_cell(cx, cy) && (x - gx) * (x - gx) + (y - gy) * (y - gy) <= radius * radius) ref[at(cx, cy)] = 0.f;
    }
  const float diag = g.cell() * std::sqrt(2.f);
  for (bool changed = true; changed;) {
    changed = false;
    for (int cy = 0; cy < h; ++cy)
      for (int cx = 0; cx < w; ++cx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = cx + dx, ny = cy + dy;
            if ((!dx && !dy) || !g.free_cell(cx, cy) || !g.free_cell(nx, ny)) continue;
            if (dx && dy && (!g.free_cell(cx + dx, cy) || !g.free_cell(cx, cy + dy))) continue;
            const float nd = ref[at(cx, cy)] + (dx && dy ? diag : g.cell());
            if (nd < ref[at(nx, ny)]) {
              ref[at(nx, ny)] = nd;
              changed = true;
            }
          }
  }
  int finite = 0;
  for (size_t k = 0; k < ref.size(); ++k) {
    ASSERT_EQ(std::memcmp(&ref[k], &field[k], sizeof(float)), 0) << "cell " << k << ": " << field[k] << " vs " << ref[k];
    finite += std::isfinite(ref[k]) && ref[k] > 0;
  }
  EXPECT_GT(finite, w * h / 2);
}

TEST(NavGrid, RejectsBadConfig) {
  EXPECT_THROW(NavGrid(kRoom, {}, {0.f, 0.2f}), std::invalid_argument);
  EXPECT_THROW(NavGrid(Rect2{0, 0, 0, 1}, {}), std::invalid_argument);
}

TEST(Spl, MatchesTheDefinition) {
  EXPECT_EQ(spl(false, 2.0, 2.0), 0.0);
  EXPECT_EQ(spl(true, 2.0, 4.0), 0.5);
  EXPECT_EQ(spl(true, 2.0, 1.0), 1.0);  // shorter than the planner's path (grid rounding)
  EXPECT_EQ(spl(true, 0.0, 0.0), 1.0);
}

}  // namespace
}  // namespace relnav
