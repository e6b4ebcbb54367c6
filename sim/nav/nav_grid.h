// Occupancy grid of the floor and geodesic distances on it: the shortest-path
// lengths behind SPL and the distance-decrease reward of the 3D task.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "graph/geometry.h"

namespace relnav {

struct NavGridConfig {
  float cell = 0.05f;         // metres per cell
  float agent_radius = 0.2f;  // obstacles grow by this much: the grid plans for the agent's centre
};

class NavGrid {
 public:
  // `bounds`: the walkable area (the room's inside); `obstacles`: footprints
  // of everything the agent collides with. Throws std::invalid_argument for an
  // empty area or a cell size <= 0.
  NavGrid(const Rect2& bounds, const std::vector<Rect2>& obstacles, const NavGridConfig& cfg = {});

  int width() const { return w_; }
  int height() const { return h_; }
  float cell() const { return cfg_.cell; }
  bool free_at(float x, float y) const;  // false outside the bounds
  bool free_cell(int cx, int cy) const { return inside(cx, cy) && free_[index(cx, cy)]; }
  std::array<int, 2> cell_of(float x, float y) const;
  // Centre (x, y) of a cell, metres: where the grid tests the agent's disc.
  std::array<float, 2> cell_centre(int cx, int cy) const {
    return {bounds_.x0 + (cx + 0.5f) * cfg_.cell, bounds_.y0 + (cy + 0.5f) * cfg_.cell};
  }

  // Distance field (metres, 8-connected moves of cell or cell*sqrt(2), no
  // corner cutting past obstacles) from every free cell to the nearest free
  // cell whose centre lies within `radius` of (gx, gy). Unreachable: +inf.
  std::vector<float> distance_field(float gx, float gy, float radius) const;
  // A field for distance_at that is 0 on the free cells reachable from (x, y)
  // by those moves and +inf elsewhere (a breadth-first fill: connectivity
  // without the distances' cost). A point in a blocked cell starts from its
  // free neighbours, as distance_at reads it.
  std::vector<float> reachable_from(float x, float y) const;
  // Value of a field at a point: its cell's, or +inf outside / blocked. A point
  // whose own cell is blocked (an agent pressed against furniture) reads the
  // nearest free neighbour within one cell.
  float distance_at(const std::vector<float>& field, float x, float y) const;

 private:
  bool inside(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < w_ && cy < h_; }
  size_t index(int cx, int cy) const { return static_cast<size_t>(cy) * w_ + cx; }

  Rect2 bounds_;
  NavGridConfig cfg_;
  int w_ = 0, h_ = 0;
  std::vector<uint8_t> free_;
};

// Success weighted by path length (Anderson et al. 2018) of one episode.
inline double spl(bool success, double shortest, double taken) {
  if (!success) return 0.0;
  const double d = taken > shortest ? taken : shortest;
  return d > 0 ? shortest / d : 1.0;
}

}  // namespace relnav
