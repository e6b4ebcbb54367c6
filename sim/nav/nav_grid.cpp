#include "sim/nav/nav_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <limits>
#include <utility>
#include <stdexcept>

namespace relnav {

NavGrid::NavGrid(const Rect2& bounds, const std::vector<Rect2>& obstacles, const NavGridConfig& cfg)
    : bounds_(bounds), cfg_(cfg) {
  if (!(cfg.cell > 0)) throw std::invalid_argument("NavGrid: cell must be > 0");
  if (!(cfg.agent_radius >= 0)) throw std::invalid_argument("NavGrid: agent_radius must be >= 0");
  if (!(bounds.x1 > bounds.x0 && bounds.y1 > bounds.y0)) throw std::invalid_argument("NavGrid: empty bounds");
  w_ = static_cast<int>(std::ceil((bounds.x1 - bounds.x0) / cfg.cell));
  h_ = static_cast<int>(std::ceil((bounds.y1 - bounds.y0) / cfg.cell));
  free_.assign(static_cast<size_t>(w_) * h_, 1);
  const float r = cfg.agent_radius;
  for (int cy = 0; cy < h_; ++cy) {
    for (int cx = 0; cx < w_; ++cx) {
      const auto [x, y] = cell_centre(cx, cy);
      // The agent's disc must fit inside the room...
      bool ok = x - r >= bounds.x0 && x + r <= bounds.x1 && y - r >= bounds.y0 && y + r <= bounds.y1;
      // ...and keep clear of every footprint (distance from centre to rectangle).
      for (size_t k = 0; ok && k < obstacles.size(); ++k) {
        const Rect2& o = obstacles[k];
        const float dx = std::max({o.x0 - x, 0.f, x - o.x1}), dy = std::max({o.y0 - y, 0.f, y - o.y1});
        ok = dx * dx + dy * dy > r * r;
      }
      free_[index(cx, cy)] = ok;
    }
  }
}

std::array<int, 2> NavGrid::cell_of(float x, float y) const {
  return {static_cast<int>(std::floor((x - bounds_.x0) / cfg_.cell)),
          static_cast<int>(std::floor((y - bounds_.y0) / cfg_.cell))};
}

bool NavGrid::free_at(float x, float y) const {
  const auto c = cell_of(x, y);
  return free_cell(c[0], c[1]);
}

std::vector<float> NavGrid::distance_field(float gx, float gy, float radius) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Over a copy of the grid with a blocked border, so that a neighbour is
  // one index away and needs no bounds check.
  const int pw = w_ + 2;
  std::vector<uint8_t> open_cell(static_cast<size_t>(pw) * (h_ + 2), 0);
  for (int cy = 0; cy < h_; ++cy)
    std::copy_n(free_.begin() + static_cast<std::ptrdiff_t>(index(0, cy)), w_,
                open_cell.begin() + static_cast<std::ptrdiff_t>((cy + 1) * pw + 1));
  std::vector<float> dist(open_cell.size(), kInf);
  // A bucket queue (Dial's algorithm) in place of a binary heap: bucket k
  // holds cells at distance [k, k + 1) straight steps, so a step always lands
  // in a later bucket and every bucket is final when reached. The field is the
  // Bellman fixed point either way, which is unique, so the floats are
  // Dijkstra's bit for bit (tests/sim/nav/test_nav_grid.cpp).
  const float straight = cfg_.cell, diag = cfg_.cell * std::sqrt(2.f);
  using Item = std::pair<float, int>;  // the distance it was queued with, the cell
  std::vector<std::vector<Item>> buckets(1);
  const auto push = [&](int p, float d, size_t at_least) {
    const size_t k = std::max(at_least, static_cast<size_t>(d / straight));
    if (k >= buckets.size()) buckets.resize(k + 1);
    buckets[k].emplace_back(d, p);
  };
  for (int cy = 0; cy < h_; ++cy)
    for (int cx = 0; cx < w_; ++cx) {
      if (!free_[index(cx, cy)]) continue;
      const auto [x, y] = cell_centre(cx, cy);
      if ((x - gx) * (x - gx) + (y - gy) * (y - gy) <= radius * radius) {
        const int p = (cy + 1) * pw + cx + 1;
        dist[static_cast<size_t>(p)] = 0.f;
        buckets[0].emplace_back(0.f, p);
      }
    }
  const int steps[4] = {1, -1, pw, -pw};
  for (size_t k = 0; k < buckets.size(); ++k) {
    // Indexed, not iterated: rounding can queue a relaxed cell into bucket k
    // itself. An entry whose cell has improved since is stale: the better
    // one is queued too.
    for (size_t i = 0; i < buckets[k].size(); ++i) {
      const auto [d, p] = buckets[k][i];
      if (d != dist[static_cast<size_t>(p)]) continue;
      const auto relax = [&](int q, float step) {
        const float nd = d + step;
        float& slot = dist[static_cast<size_t>(q)];
        if (nd < slot) {
          slot = nd;
          push(q, nd, k);
        }
      };
      for (int s : steps)
        if (open_cell[static_cast<size_t>(p + s)]) relax(p + s, straight);
      // A diagonal move needs both side cells free: no squeezing past a corner.
      for (int sx : {1, -1})
        for (int sy : {pw, -pw})
          if (open_cell[static_cast<size_t>(p + sx + sy)] && open_cell[static_cast<size_t>(p + sx)] &&
              open_cell[static_cast<size_t>(p + sy)])
            relax(p + sx + sy, diag);
    }
    std::vector<Item>().swap(buckets[k]);
  }
  std::vector<float> out(free_.size());
  for (int cy = 0; cy < h_; ++cy)
    std::copy_n(dist.begin() + static_cast<std::ptrdiff_t>((cy + 1) * pw + 1), w_,
                out.begin() + static_cast<std::ptrdiff_t>(index(0, cy)));
  return out;
}

std::vector<float> NavGrid::reachable_from(float x, float y) const {
  std::vector<float> field(free_.size(), std::numeric_limits<float>::infinity());
  std::vector<int> queue;
  const auto c = cell_of(x, y);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int sx = c[0] + dx, sy = c[1] + dy;
      if (!free_cell(sx, sy) || ((dx || dy) && free_cell(c[0], c[1]))) continue;
      field[index(sx, sy)] = 0.f;
      queue.push_back(static_cast<int>(index(sx, sy)));
    }
  for (size_t k = 0; k < queue.size(); ++k) {
    const int cx = queue[k] % w_, cy = queue[k] / w_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy;
        if ((!dx && !dy) || !free_cell(nx, ny) || field[index(nx, ny)] == 0.f) continue;
        if (dx && dy && (!free_cell(cx + dx, cy) || !free_cell(cx, cy + dy))) continue;  // as distance_field
        field[index(nx, ny)] = 0.f;
        queue.push_back(static_cast<int>(index(nx, ny)));
      }
  }
  return field;
}

float NavGrid::distance_at(const std::vector<float>& field, float x, float y) const {
  const auto c = cell_of(x, y);
  if (free_cell(c[0], c[1])) return field[index(c[0], c[1])];
  float best = std::numeric_limits<float>::infinity();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (free_cell(c[0] + dx, c[1] + dy)) best = std::min(best, field[index(c[0] + dx, c[1] + dy)]);
  return best;
}

}  // namespace relnav
