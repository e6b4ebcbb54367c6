// The evaluation contract every task, policy and experiment shares: which
// episodes are held out, and how finished episodes add up to SR, SPL, length
// and outcome counts (docs/training.md, "Evaluation").
#pragma once

#include <array>
#include <cstdint>

#include "sim/env/env.h"

namespace relnav {

// Episode seeds from here up are evaluation's; BatchedEnv draws training
// seeds below it.
inline constexpr uint64_t kEvalSeedBase = 1ull << 63;

// Episode k of evaluation run `seed`: kEvalSeedBase + seed * 2^32 + k.
// Throws std::invalid_argument unless seed < 2^31 and 0 <= k < 2^32.
uint64_t eval_episode_seed(uint64_t seed, int64_t k);

// "target", "twin", "nothing_in_reach", "step_limit" ("none" for kNone).
const char* outcome_name(Outcome o);

struct EvalResult {
  double success_rate = 0;
  double std_error = 0;  // sqrt(p (1 - p) / n)
  int64_t episodes = 0;
  double spl = 0;             // mean SPL (navigation tasks; 0 for a one-step choice)
  double episode_length = 0;  // mean steps per episode
  std::array<int64_t, kNumOutcomes> outcomes{};  // index: Outcome
  // The exploratory task: episodes whose agent stood in the goal's room, and
  // the mean count of rooms stood in (EpisodeInfo); 0 elsewhere.
  int64_t goal_room_entered = 0;
  double rooms_entered = 0;
};

// Sums over finished episodes, and the EvalResult they make.
class EvalTally {
 public:
  void add(const StepOutput& last);  // an episode's last step, outcome counted
  EvalResult result() const;

 private:
  int64_t episodes_ = 0, wins_ = 0, steps_ = 0, goal_room_ = 0, rooms_ = 0;
  double spl_ = 0;
  std::array<int64_t, kNumOutcomes> outcomes_{};
};

}  // namespace relnav
