// A home's floor plan drawn from a seed, for the exploratory search task:
// rooms on a grid of cells, each of a type, walls between them with doorways
// that connect every room. Plain geometry (x-y metres, the floor at z = 0); the
// explore scene turns it into walls, furniture and objects. Rules in
// docs/task-explore.md, "Homes".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graph/geometry.h"

namespace relnav {

enum class RoomType : int { kLivingRoom = 0, kKitchen, kBedroom, kBathroom, kStudy, kCorridor };
inline constexpr int kNumRoomTypes = 6;
const char* room_type_name(RoomType t);  // "living_room", "kitchen", ...
// False when `name` is not a room type.
bool room_type_from_name(const std::string& name, RoomType* out);

inline constexpr int kMinRooms = 2, kMaxRooms = 12;

struct HomeLayoutConfig {
  int min_rooms = 4, max_rooms = 6;                  // drawn uniformly in [min, max]
  float min_room_side = 3.5f, max_room_side = 5.0f;  // each grid column's width and row's depth, interior
  float door_width = 1.0f;                           // the opening, metres
  float door_margin = 0.3f;                          // an opening keeps this far from the wall's ends
  float extra_door_prob = 0.3f;                      // a door between rooms the spanning tree left apart
  float wall_thickness = 0.1f;
  float wall_height = 2.5f;
  void validate() const;  // std::invalid_argument naming the field
};

struct RoomPlan {
  RoomType type = RoomType::kLivingRoom;
  Rect2 interior;       // inside the walls
  int cell_x = 0, cell_y = 0;  // its grid cell
};

struct Doorway {
  int room_a = 0, room_b = 0;  // room_a < room_b
  Rect2 opening;               // the gap in the wall, across its thickness
};

struct HomeLayout {
  uint64_t seed = 0;
  std::vector<RoomPlan> rooms;
  std::vector<Doorway> doors;
  std::vector<Rect2> walls;  // footprints of wall boxes, floor to wall_height
  float wall_height = 0, wall_thickness = 0;
  Rect2 bounds;              // everything, outer walls included

  // The room whose interior holds (x, y), or -1 (a wall, a doorway, outside).
  int room_at(float x, float y) const;
  // The rooms a doorway joins to each room, ascending.
  std::vector<std::vector<int>> neighbours() const;
  // The fewest doorways between two rooms (-1 when none leads there).
  int doors_between(int room_a, int room_b) const;
};

// Whether two floor rectangles overlap with positive area (touching edges do not).
bool rects_overlap(const Rect2& a, const Rect2& b);
// Distance in x-y from (x, y) to a floor rectangle; 0 inside it.
float rect_distance(float x, float y, const Rect2& r);

// Deterministic: the same config and seed give the same layout. Rooms grow
// from one cell into a connected set of grid cells (the next cell drawn from
// the free cells beside those taken); every room pair that shares a wall may
// get a doorway, and a random spanning tree of them always does.
HomeLayout generate_home_layout(const HomeLayoutConfig& cfg, uint64_t seed);

// Why `layout` breaks the rules, or "" when it keeps them: rooms inside the
// bounds and apart, doorways between rooms that share a wall and wide enough
// for a disc of `agent_radius`, every room reachable from every other.
std::string verify_home_layout(const HomeLayout& layout, float agent_radius);

}  // namespace relnav
