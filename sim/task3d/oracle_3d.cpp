#include "sim/task3d/oracle_3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace relnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

// The oracle has arrived within this many metres of its viewpoint.
constexpr float kArrive = 0.1f;

void Oracle3D::plan(const Env3D& env) {
  const Env3DConfig& cfg = env.config();
  const NavGrid& grid = env.nav_grid();
  const Vec3f start = env.agent().position;
  const int target = env.scene().target_id;
  const Vec3f tc = env.world().body(target).aabb.centre();
  const std::vector<float> from_start = grid.distance_field(start[0], start[1], grid.cell());  // >= 1 source cell
  const int thr = cfg.visible_pixel_threshold();
  const int stride = std::max(1, static_cast<int>(std::lround(0.2f / grid.cell())));
  // Best so far per tier: 0 = clearly visible, 1 = visible, 2 = anything.
  float best_d[3] = {kInf, kInf, kInf};
  int best_px = -1;
  Vec3f best[3] = {start, start, start};
  for (int cy = 0; cy < grid.height(); cy += stride)
    for (int cx = 0; cx < grid.width(); cx += stride) {
      const auto [x, y] = grid.cell_centre(cx, cy);
      const Vec3f p{x, y, 0.f};
      if (!grid.free_cell(cx, cy) || !env.collision_free(p)) continue;
      // Well inside the choose region, so that arriving near the viewpoint is arriving in it.
      if (std::hypot(x - tc[0], y - tc[1]) > cfg.choose_radius - 2 * kArrive) continue;
      const float d = grid.distance_at(from_start, x, y);
      if (!std::isfinite(d)) continue;
      AgentPose3 pose;
      pose.position = p;
      pose.yaw = static_cast<float>(lattice_heading(heading_to(p, tc), cfg.turn_deg) * kPi / 180.0);
      const int px = env.pixels_from(pose, target);
      const bool better[3] = {px >= 2 * thr && d < best_d[0], px >= thr && d < best_d[1], px > best_px};
      for (int t = 0; t < 3; ++t)
        if (better[t]) best[t] = p;
      if (better[0]) best_d[0] = d;
      if (better[1]) best_d[1] = d;
      if (better[2]) best_px = px;
    }
  const Vec3f vp = std::isfinite(best_d[0]) ? best[0] : std::isfinite(best_d[1]) ? best[1] : best[2];
  field_ = grid.distance_field(vp[0], vp[1], kArrive);
}

int Oracle3D::act(const Env3D& env) {
  if (env.episode_seed() != seed_ || env.episode_steps() != next_step_) {
    seed_ = env.episode_seed();
    plan(env);
  }
  next_step_ = env.episode_steps() + 1;
  const Env3DConfig& cfg = env.config();
  const NavGrid& grid = env.nav_grid();
  const Vec3f pos = env.agent().position;
  const double yaw = env.yaw_deg();
  // Where a move along heading h would end, by the env's own move model.
  const auto value_after_move = [&](double h) {
    const Vec3f reached = env.move_end(pos, h);
    return grid.distance_at(field_, reached[0], reached[1]);
  };
  float best = value_after_move(yaw);
  int best_k = 0;
  const float here = grid.distance_at(field_, pos[0], pos[1]);
  if (here > 0.f) {
    const int half = static_cast<int>(std::floor(180.0 / cfg.turn_deg));
    for (int k = 1; k <= half; ++k)
      for (int sgn : {1, -1}) {
        const float v = value_after_move(yaw + sgn * k * double(cfg.turn_deg));
        if (v < best - 1e-4f) {  // a strict gain, so ties keep the current heading
          best = v;
          best_k = sgn * k;
        }
      }
  }
  // At the viewpoint, or stuck in the choose region: face the target and choose.
  const bool stuck = !(std::min(best, here) < here - 1e-4f);
  if (here <= 0.f || (stuck && env.goal_distance() <= 0.f)) {
    const Vec3f tc = env.world().body(env.scene().target_id).aabb.centre();
    // Within half a turn of it: the nearest heading the agent can take.
    const double diff = wrap_deg(heading_to(pos, tc) - yaw);
    if (std::fabs(diff) > 0.5 * cfg.turn_deg + 1e-9) return diff > 0 ? kActTurnLeft : kActTurnRight;
    return kActChoose;
  }
  if (best_k == 0) return kActForward;
  return best_k > 0 ? kActTurnLeft : kActTurnRight;
}

}  // namespace relnav
