#include "sim/env/evaluation.h"

#include <cmath>
#include <stdexcept>

namespace relnav {

uint64_t eval_episode_seed(uint64_t seed, int64_t k) {
  if (seed >= (1ull << 31)) throw std::invalid_argument("evaluation seed must be below 2^31");
  if (k < 0 || k >= (1ll << 32)) throw std::invalid_argument("evaluation episode index out of range");
  return kEvalSeedBase + (seed << 32) + static_cast<uint64_t>(k);
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kTarget: return "target";
    case Outcome::kTwin: return "twin";
    case Outcome::kNothing: return "nothing_in_reach";
    case Outcome::kStepLimit: return "step_limit";
    case Outcome::kNone: break;
  }
  return "none";
}

void EvalTally::add(const StepOutput& last) {
  ++episodes_;
  wins_ += last.info.success;
  spl_ += last.info.spl;
  steps_ += last.info.episode_steps;
  goal_room_ += last.info.goal_room_entered;
  rooms_ += last.info.rooms_entered;
  if (last.info.outcome != Outcome::kNone) ++outcomes_[static_cast<size_t>(last.info.outcome)];
}

EvalResult EvalTally::result() const {
  EvalResult r;
  r.episodes = episodes_;
  r.outcomes = outcomes_;
  r.goal_room_entered = goal_room_;
  if (episodes_ == 0) return r;
  const double n = static_cast<double>(episodes_);
  r.success_rate = static_cast<double>(wins_) / n;
  r.std_error = std::sqrt(r.success_rate * (1 - r.success_rate) / n);
  r.spl = spl_ / n;
  r.episode_length = static_cast<double>(steps_) / n;
  r.rooms_entered = static_cast<double>(rooms_) / n;
  return r;
}

}  // namespace relnav
