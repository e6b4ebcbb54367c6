#include "sim/task2d/env_2d.h"

#include <stdexcept>

#include "sim/task2d/render_2d.h"

namespace relnav {

EnvSpec env_2d_spec(const Env2DConfig& cfg) {
  EnvSpec s;
  s.task = "2d";
  s.width = cfg.width;
  s.height = cfg.height;
  s.has_depth = false;
  s.action_names = {"left", "right"};
  s.vocabulary = vocabulary_2d();
  s.max_episode_steps = 1;
  // The room, two planes, two circles and the distractors; each shape is in
  // the room, and each non-plane shape relates to at most both planes.
  const int shapes = 4 + cfg.max_distractors;
  s.max_nodes = 1 + shapes;
  s.max_edges = shapes + 2 * (shapes - 2);
  return s;
}

Goal goal_2d(EdgeType relation) {
  Goal g;
  g.relation = relation;
  g.target_category = kCatCircle;
  g.reference_category = kCatRectangle;
  g.text = relation == EdgeType::kAbove ? "circle above rectangle" : "circle below rectangle";
  return g;
}

Env2D::Env2D(const Env2DConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  spec_ = env_2d_spec(cfg_);
}

const Observation& Env2D::reset(uint64_t seed) {
  episode_seed_ = seed;
  rng_.reseed(seed);
  generate_scene_2d(cfg_, &rng_, &scene_);
  if (rgb_target_)
    render_scene_2d(scene_, ImageSpan<uint8_t>{rgb_target_, cfg_.height, cfg_.width, 3});
  else
    render_scene_2d(scene_, &obs_.rgb);
  build_graph_2d(scene_, &obs_.graph);
  if (obs_.goal.text.empty() || obs_.goal.relation != scene_.goal_relation)
    obs_.goal = goal_2d(scene_.goal_relation);
  active_ = true;
  return obs_;
}

bool Env2D::set_rgb_target(uint8_t* rgb) {
  rgb_target_ = rgb;
  obs_.rgb = ImageU8{};
  return true;
}

StepOutput Env2D::step(int action) {
  if (!active_) throw std::logic_error("Env2D::step: call reset() first (the episode has ended)");
  if (action < 0 || action >= spec_.num_actions())
    throw std::invalid_argument("Env2D::step: action " + std::to_string(action) +
                                " outside 0..1 (0 = left, 1 = right)");
  active_ = false;
  StepOutput out;
  out.observation = &obs_;
  out.info.correct_action = scene_.correct_action();
  out.info.success = action == out.info.correct_action;
  out.info.outcome = out.info.success ? Outcome::kTarget : Outcome::kTwin;  // the other half holds the twin
  out.info.episode_steps = 1;
  out.info.num_distractors = scene_.num_distractors();
  out.info.episode_seed = episode_seed_;
  out.reward = out.info.success ? 1.f : 0.f;
  out.done = true;
  return out;
}

}  // namespace relnav
