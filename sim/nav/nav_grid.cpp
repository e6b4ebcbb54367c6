#include "sim/nav/nav_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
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
  std::vector<float> dist(free_.size(), kInf);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (int cy = 0; cy < h_; ++cy)
    for (int cx = 0; cx < w_; ++cx) {
      if (!free_[index(cx, cy)]) continue;
      const auto [x, y] = cell_centre(cx, cy);
      if ((x - gx) * (x - gx) + (y - gy) * (y - gy) <= radius * radius) {
        dist[index(cx, cy)] = 0.f;
        open.emplace(0.f, static_cast<int>(index(cx, cy)));
      }
    }
  const float diag = cfg_.cell * std::sqrt(2.f);
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[static_cast<size_t>(i)]) continue;
    const int cx = i % w_, cy = i / w_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = cx + dx, ny = cy + dy;
        if (!free_cell(nx, ny)) continue;
        // A diagonal move needs both side cells free: no squeezing past a corner.
        if (dx && dy && (!free_cell(cx + dx, cy) || !free_cell(cx, cy + dy))) continue;
        const float nd = d + (dx && dy ? diag : cfg_.cell);
        float& slot = dist[index(nx, ny)];
        if (nd < slot) {
          slot = nd;
          open.emplace(nd, static_cast<int>(index(nx, ny)));
        }
      }
  }
  return dist;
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
