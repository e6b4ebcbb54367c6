#include "sim/task3d/oracle_3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

namespace relnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

// The oracle has arrived within this many metres of its viewpoint.
constexpr float kArrive = 0.1f;
// How far the final search looks ahead (moves and turns), and its budget.
constexpr int kSearchDepth = 10;
constexpr size_t kSearchNodes = 20000;
constexpr int kSearchRenders = 400;

void Oracle3D::plan(const Env3D& env) {
  const Vec3f vp = env.witness().position;
  field_ = env.nav_grid().distance_field(vp[0], vp[1], kArrive);
}

bool Oracle3D::search(const Env3D& env) {
  struct Node {
    Vec3f position;
    double yaw;
    int parent, action, depth;
  };
  const Env3DConfig& cfg = env.config();
  const int target = env.scene().target_id;
  std::vector<Node> nodes{{env.agent().position, env.yaw_deg(), -1, -1, 0}};
  std::set<std::tuple<long, long, long>> visited;
  const auto key = [&](const Vec3f& p, double yaw) {
    return std::make_tuple(std::lround(p[0] / 0.01f), std::lround(p[1] / 0.01f), std::lround(yaw / cfg.turn_deg));
  };
  visited.insert(key(nodes[0].position, nodes[0].yaw));
  const Vec3f tc = env.world().body(target).aabb.centre();
  int renders = 0;
  for (size_t i = 0; i < nodes.size() && nodes.size() < kSearchNodes; ++i) {
    const Node n = nodes[i];
    AgentPose3 pose;
    pose.position = n.position;
    pose.yaw = static_cast<float>(n.yaw * kPi / 180.0);
    // Only poses facing the target (within a turn and a half) are rendered:
    // the others pass through.
    const bool facing = std::fabs(wrap_deg(heading_to(n.position, tc) - n.yaw)) <= 1.5 * cfg.turn_deg;
    if (i == 0 ? env.choice_now() == target
               : facing && renders++ < kSearchRenders && env.choice_from(pose) == target) {
      script_.assign(1, kActChoose);
      for (int j = static_cast<int>(i); nodes[static_cast<size_t>(j)].parent >= 0; j = nodes[static_cast<size_t>(j)].parent)
        script_.insert(script_.begin(), nodes[static_cast<size_t>(j)].action);
      return true;
    }
    if (n.depth == kSearchDepth) continue;
    for (int a : {kActTurnLeft, kActTurnRight, kActForward}) {
      Node c{n.position, n.yaw, static_cast<int>(i), a, n.depth + 1};
      if (a == kActForward) c.position = env.move_end(n.position, n.yaw);
      else c.yaw = wrap_deg(n.yaw + (a == kActTurnLeft ? cfg.turn_deg : -cfg.turn_deg));
      if (visited.insert(key(c.position, c.yaw)).second) nodes.push_back(c);
    }
  }
  return false;
}

int Oracle3D::act(const Env3D& env) {
  if (env.episode_seed() != seed_ || env.episode_steps() != next_step_) {
    seed_ = env.episode_seed();
    plan(env);
    script_.clear();
  }
  next_step_ = env.episode_steps() + 1;
  if (!script_.empty()) {
    const int a = script_.front();
    script_.erase(script_.begin());
    return a;
  }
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
  // At the viewpoint, or stuck in the choose region: the shortest way to a
  // pose where choose picks the target, usually a turn or two to face it.
  const bool stuck = !(std::min(best, here) < here - 1e-4f);
  if (here <= 0.f || (stuck && env.goal_distance() <= 0.f)) {
    if (!search(env)) return kActChoose;  // none near: choose where it stands
    const int a = script_.front();
    script_.erase(script_.begin());
    return a;
  }
  if (best_k == 0) return kActForward;
  return best_k > 0 ? kActTurnLeft : kActTurnRight;
}

}  // namespace relnav
