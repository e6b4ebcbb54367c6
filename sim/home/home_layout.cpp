#include "sim/home/home_layout.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "sim/base/rng.h"

namespace relnav {

namespace {

constexpr std::array<const char*, kNumRoomTypes> kRoomTypeNames{"living_room", "kitchen", "bedroom",
                                                               "bathroom",    "study",   "corridor"};

using Cell = std::pair<int, int>;  // grid x, y
constexpr std::array<Cell, 4> kSides{{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}};

Cell plus(const Cell& c, const Cell& d) { return {c.first + d.first, c.second + d.second}; }

// Cells grown from (0, 0): each next one drawn from the free cells beside the
// taken ones, weighted by the square of how many taken cells it touches and
// kept within a square of ceil(sqrt(n)) + 1 cells a side (compact homes).
std::vector<Cell> grow_cells(int n, Rng* rng) {
  const int span = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))) + 1;
  std::vector<Cell> taken{{0, 0}};
  std::map<Cell, int> index{{{0, 0}, 0}};
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  auto within = [&](const Cell& c) {
    return std::max(x1, c.first) - std::min(x0, c.first) < span && std::max(y1, c.second) - std::min(y0, c.second) < span;
  };
  while (static_cast<int>(taken.size()) < n) {
    std::map<Cell, int> touching;  // ordered: the draw does not depend on hashing
    for (const Cell& c : taken)
      for (const Cell& d : kSides)
        if (const Cell f = plus(c, d); !index.count(f) && within(f)) ++touching[f];
    int total = 0;
    for (const auto& [cell, k] : touching) total += k * k;
    int pick = static_cast<int>(rng->uniform_int(0, total - 1));
    for (const auto& [cell, k] : touching) {
      if (pick < k * k) {
        index[cell] = static_cast<int>(taken.size());
        taken.push_back(cell);
        x0 = std::min(x0, cell.first), x1 = std::max(x1, cell.first);
        y0 = std::min(y0, cell.second), y1 = std::max(y1, cell.second);
        break;
      }
      pick -= k * k;
    }
  }
  return taken;
}

// Every type once (in random order) before any repeats; repeats drawn from
// the types a home has several of.
std::vector<RoomType> draw_room_types(int n, Rng* rng) {
  std::vector<RoomType> deck;
  for (int t = 0; t < kNumRoomTypes; ++t) deck.push_back(static_cast<RoomType>(t));
  for (int i = kNumRoomTypes - 1; i > 0; --i) std::swap(deck[i], deck[rng->uniform_int(0, i)]);
  constexpr std::array<RoomType, 3> kRepeats{RoomType::kBedroom, RoomType::kBathroom, RoomType::kStudy};
  std::vector<RoomType> types(deck.begin(), deck.begin() + std::min(n, kNumRoomTypes));
  while (static_cast<int>(types.size()) < n) types.push_back(kRepeats[rng->uniform_int(0, kRepeats.size() - 1)]);
  return types;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) { return parent[a] == a ? a : parent[a] = find(parent[a]); }
  bool join(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent[b] = a;
    return true;
  }
};

// Grid lines: the wall centres between columns (rows), from interior sizes.
std::vector<float> grid_lines(const std::vector<float>& sides, float wall) {
  std::vector<float> lines{0.f};
  for (float s : sides) lines.push_back(lines.back() + s + wall);
  return lines;
}

}  // namespace

float rect_distance(float x, float y, const Rect2& r) {
  const float dx = std::max({r.x0 - x, 0.f, x - r.x1}), dy = std::max({r.y0 - y, 0.f, y - r.y1});
  return std::sqrt(dx * dx + dy * dy);
}

bool rects_overlap(const Rect2& a, const Rect2& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

const char* room_type_name(RoomType t) { return kRoomTypeNames.at(static_cast<size_t>(t)); }

bool room_type_from_name(const std::string& name, RoomType* out) {
  for (int t = 0; t < kNumRoomTypes; ++t)
    if (name == kRoomTypeNames[t]) {
      *out = static_cast<RoomType>(t);
      return true;
    }
  return false;
}

void HomeLayoutConfig::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (min_rooms < kMinRooms || max_rooms > kMaxRooms || min_rooms > max_rooms)
    fail("rooms must be a range within " + std::to_string(kMinRooms) + ".." + std::to_string(kMaxRooms) + ", not " +
         std::to_string(min_rooms) + ":" + std::to_string(max_rooms));
  if (!(door_width > 0) || !(door_margin >= 0)) fail("door_width must be > 0 and door_margin >= 0");
  if (!(min_room_side >= door_width + 2 * door_margin) || !(max_room_side >= min_room_side) || max_room_side > 20)
    fail("room sides must satisfy door_width + 2 door_margin <= min_room_side <= max_room_side <= 20");
  if (!(extra_door_prob >= 0 && extra_door_prob <= 1)) fail("extra_door_prob must be in [0, 1]");
  if (!(wall_thickness > 0 && wall_thickness <= 1)) fail("wall_thickness must be in (0, 1]");
  if (!(wall_height > 0 && wall_height <= 10)) fail("wall_height must be in (0, 10]");
}

int HomeLayout::room_at(float x, float y) const {
  for (size_t i = 0; i < rooms.size(); ++i) {
    const Rect2& r = rooms[i].interior;
    if (x >= r.x0 && x <= r.x1 && y >= r.y0 && y <= r.y1) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::vector<int>> HomeLayout::neighbours() const {
  std::vector<std::vector<int>> n(rooms.size());
  for (const Doorway& d : doors) {
    n[d.room_a].push_back(d.room_b);
    n[d.room_b].push_back(d.room_a);
  }
  for (auto& v : n) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return n;
}

int HomeLayout::doors_between(int room_a, int room_b) const {
  const std::vector<std::vector<int>> next = neighbours();
  std::vector<int> dist(rooms.size(), -1);
  std::deque<int> queue{room_a};
  dist.at(room_a) = 0;
  while (!queue.empty()) {
    const int r = queue.front();
    queue.pop_front();
    for (int m : next[r])
      if (dist[m] < 0) {
        dist[m] = dist[r] + 1;
        queue.push_back(m);
      }
  }
  return dist.at(room_b);
}

HomeLayout generate_home_layout(const HomeLayoutConfig& cfg, uint64_t seed) {
  cfg.validate();
  Rng rng(derive_seed(seed, 0x686f6d65));  // "home": apart from the scene's other draws
  const int n = static_cast<int>(rng.uniform_int(cfg.min_rooms, cfg.max_rooms));
  std::vector<Cell> cells = grow_cells(n, &rng);
  int min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  for (const Cell& c : cells) {
    min_x = std::min(min_x, c.first), max_x = std::max(max_x, c.first);
    min_y = std::min(min_y, c.second), max_y = std::max(max_y, c.second);
  }
  std::vector<float> widths(max_x - min_x + 1), depths(max_y - min_y + 1);
  for (float& w : widths) w = rng.uniformf(cfg.min_room_side, cfg.max_room_side);
  for (float& d : depths) d = rng.uniformf(cfg.min_room_side, cfg.max_room_side);
  const float t = cfg.wall_thickness, half = 0.5f * t;
  const std::vector<float> xs = grid_lines(widths, t), ys = grid_lines(depths, t);
  const std::vector<RoomType> types = draw_room_types(n, &rng);

  HomeLayout home;
  home.seed = seed;
  home.wall_height = cfg.wall_height;
  home.wall_thickness = cfg.wall_thickness;
  std::map<Cell, int> room_of;
  for (int i = 0; i < n; ++i) {
    const int gx = cells[i].first - min_x, gy = cells[i].second - min_y;
    home.rooms.push_back({types[i], {xs[gx] + half, ys[gy] + half, xs[gx + 1] - half, ys[gy + 1] - half}, gx, gy});
    room_of[{gx, gy}] = i;
  }
  // Room pairs that share a wall, in a drawn order: a spanning tree of them
  // gets doorways, the rest each with extra_door_prob.
  std::vector<std::pair<int, int>> shared;
  for (int i = 0; i < n; ++i)
    for (const Cell& d : {Cell{1, 0}, Cell{0, 1}})
      if (const auto it = room_of.find(plus({home.rooms[i].cell_x, home.rooms[i].cell_y}, d)); it != room_of.end())
        shared.emplace_back(i, it->second);
  for (size_t i = shared.size(); i > 1; --i) std::swap(shared[i - 1], shared[rng.uniform_int(0, i - 1)]);
  UnionFind tree(n);
  std::map<std::pair<int, int>, float> door_at;  // room pair -> the opening's centre along the wall
  for (const auto& [a, b] : shared) {
    const bool door = tree.join(a, b) || rng.bernoulli(cfg.extra_door_prob);
    const RoomPlan& ra = home.rooms[a];
    const bool east = home.rooms[b].cell_x != ra.cell_x;  // else north
    const float lo = (east ? ra.interior.y0 : ra.interior.x0) + cfg.door_margin + 0.5f * cfg.door_width;
    const float hi = (east ? ra.interior.y1 : ra.interior.x1) - cfg.door_margin - 0.5f * cfg.door_width;
    const float centre = rng.uniformf(lo, hi);
    if (door) door_at[{std::min(a, b), std::max(a, b)}] = centre;
  }
  // Walls: each room's east and north walls, and its west and south ones
  // where no room lies beyond; a doorway splits its wall in two.
  auto wall = [&](bool vertical, float line, float from, float to, const float* gap) {
    auto box = [&](float a, float b) {
      home.walls.push_back(vertical ? Rect2{line - half, a, line + half, b} : Rect2{a, line - half, b, line + half});
    };
    if (gap == nullptr) return box(from, to);
    box(from, *gap - 0.5f * cfg.door_width);
    box(*gap + 0.5f * cfg.door_width, to);
  };
  for (int i = 0; i < n; ++i) {
    const RoomPlan& r = home.rooms[i];
    const int gx = r.cell_x, gy = r.cell_y;
    for (const Cell& d : kSides) {
      const auto beyond = room_of.find(plus({gx, gy}, d));
      const bool outer = beyond == room_of.end();
      if (!outer && (d.first < 0 || d.second < 0)) continue;  // that room draws it
      const bool vertical = d.first != 0;
      const float line = vertical ? xs[gx + (d.first > 0)] : ys[gy + (d.second > 0)];
      const float from = (vertical ? ys[gy] : xs[gx]) - half, to = (vertical ? ys[gy + 1] : xs[gx + 1]) + half;
      const float* gap = nullptr;
      if (!outer)
        if (const auto it = door_at.find({std::min(i, beyond->second), std::max(i, beyond->second)}); it != door_at.end()) {
          gap = &it->second;
          const float g0 = it->second - 0.5f * cfg.door_width, g1 = it->second + 0.5f * cfg.door_width;
          home.doors.push_back({std::min(i, beyond->second), std::max(i, beyond->second),
                                vertical ? Rect2{line - half, g0, line + half, g1} : Rect2{g0, line - half, g1, line + half}});
        }
      wall(vertical, line, from, to, gap);
    }
  }
  std::sort(home.doors.begin(), home.doors.end(), [](const Doorway& a, const Doorway& b) {
    return std::make_pair(a.room_a, a.room_b) < std::make_pair(b.room_a, b.room_b);
  });
  home.bounds = {xs.front() - half, ys.front() - half, xs.back() + half, ys.back() + half};
  return home;
}

std::string verify_home_layout(const HomeLayout& home, float agent_radius) {
  const int n = static_cast<int>(home.rooms.size());
  if (n == 0) return "no rooms";
  for (int i = 0; i < n; ++i) {
    const Rect2& r = home.rooms[i].interior;
    if (r.x0 < home.bounds.x0 || r.y0 < home.bounds.y0 || r.x1 > home.bounds.x1 || r.y1 > home.bounds.y1)
      return "room " + std::to_string(i) + " lies outside the home's bounds";
    for (int j = i + 1; j < n; ++j)
      if (rects_overlap(r, home.rooms[j].interior)) return "rooms " + std::to_string(i) + " and " + std::to_string(j) + " overlap";
    for (const Rect2& w : home.walls)
      if (rects_overlap(r, w)) return "a wall cuts into room " + std::to_string(i);
  }
  for (const Doorway& d : home.doors) {
    const RoomPlan &a = home.rooms.at(d.room_a), &b = home.rooms.at(d.room_b);
    if (std::abs(a.cell_x - b.cell_x) + std::abs(a.cell_y - b.cell_y) != 1)
      return "a doorway joins rooms " + std::to_string(d.room_a) + " and " + std::to_string(d.room_b) + ", which share no wall";
    const float width = std::max(d.opening.x1 - d.opening.x0, d.opening.y1 - d.opening.y0);
    if (width <= 2 * agent_radius)
      return "the doorway between rooms " + std::to_string(d.room_a) + " and " + std::to_string(d.room_b) +
             " is too narrow for the agent";
    for (const Rect2& w : home.walls)
      if (rects_overlap(d.opening, w)) return "a wall blocks the doorway between rooms " + std::to_string(d.room_a) + " and " +
                                         std::to_string(d.room_b);
  }
  for (int r = 1; r < n; ++r)
    if (home.doors_between(0, r) < 0) return "room " + std::to_string(r) + " cannot be reached from room 0";
  return "";
}

}  // namespace relnav
