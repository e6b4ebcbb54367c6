#include "sim/home/home_world.h"

#include <string>

#include "sim/asset/vocabulary_3d.h"

namespace relnav {

WorldSpec home_world_spec(const HomeLayout& home) {
  WorldSpec w;
  const Vocabulary& vocab = vocabulary_home();
  for (const RoomPlan& r : home.rooms)
    w.rooms.push_back({{{r.interior.x0, r.interior.y0, 0}, {r.interior.x1, r.interior.y1, home.wall_height}},
                       vocab.id(room_type_name(r.type))});
  const float half = 0.5f * home.wall_thickness;
  for (size_t i = 0; i < home.rooms.size(); ++i) {
    const Rect2& r = home.rooms[i].interior;
    BodySpec floor = body_spec("floor_" + std::to_string(i), "floor", {0.5f * (r.x0 + r.x1), 0.5f * (r.y0 + r.y1), 0});
    floor.scale = {r.x1 - r.x0 + 2 * half, r.y1 - r.y0 + 2 * half, 0.1f};
    w.bodies.push_back(floor);
  }
  for (size_t i = 0; i < home.walls.size(); ++i) {
    const Rect2& f = home.walls[i];
    BodySpec wall = body_spec("wall_" + std::to_string(i), "wall", {0.5f * (f.x0 + f.x1), 0.5f * (f.y0 + f.y1), 0});
    wall.scale = {f.x1 - f.x0, f.y1 - f.y0, home.wall_height};
    w.bodies.push_back(wall);
  }
  return w;
}

}  // namespace relnav
