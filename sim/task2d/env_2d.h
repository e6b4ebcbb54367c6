// The 2D relational choice task of the seed report: a one-step bandit.
// Actions: 0 = left, 1 = right. Reward 1 when the chosen half satisfies the goal.
#pragma once

#include "sim/env/env.h"
#include "sim/task2d/scene_2d.h"

namespace relnav {

class Env2D final : public Env {
 public:
  explicit Env2D(const Env2DConfig& cfg);  // validates cfg

  const EnvSpec& spec() const override { return spec_; }
  const Observation& reset(uint64_t seed) override;
  StepOutput step(int action) override;
  const Observation& observation() const override { return obs_; }
  bool set_rgb_target(uint8_t* rgb) override;

  const Env2DConfig& config() const { return cfg_; }
  const Scene2D& scene() const { return scene_; }

 private:
  Env2DConfig cfg_;
  EnvSpec spec_;
  Scene2D scene_;
  Observation obs_;
  Rng rng_;
  uint8_t* rgb_target_ = nullptr;
  uint64_t episode_seed_ = 0;
  bool active_ = false;
};

EnvSpec env_2d_spec(const Env2DConfig& cfg);
Goal goal_2d(EdgeType relation);

}  // namespace relnav
