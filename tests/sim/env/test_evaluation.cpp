#include "sim/env/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/env/batched_env.h"
#include "sim/task/task_config.h"

namespace relnav {
namespace {

TEST(Evaluation, UsesSeedsTrainingNeverDraws) {
  EXPECT_GE(eval_episode_seed(0, 0), kEvalSeedBase);
  EXPECT_EQ(eval_episode_seed(2, 5), kEvalSeedBase + (2ull << 32) + 5);
  EXPECT_GT(eval_episode_seed(1, 0), eval_episode_seed(0, 999999));
  EXPECT_THROW(eval_episode_seed(1ull << 31, 0), std::invalid_argument);
  EXPECT_THROW(eval_episode_seed(0, -1), std::invalid_argument);
  EXPECT_THROW(eval_episode_seed(0, 1ll << 32), std::invalid_argument);
}

StepOutput last_step(bool success, Outcome outcome, int steps, double spl) {
  StepOutput o;
  o.done = true;
  o.info.success = success;
  o.info.outcome = outcome;
  o.info.episode_steps = steps;
  o.info.spl = spl;
  return o;
}

TEST(Evaluation, TallyGivesRateErrorSplLengthAndOutcomes) {
  EvalTally tally;
  EXPECT_EQ(tally.result().episodes, 0);
  EXPECT_EQ(tally.result().success_rate, 0.0);
  tally.add(last_step(true, Outcome::kTarget, 10, 0.5));
  tally.add(last_step(false, Outcome::kTwin, 20, 0.0));
  tally.add(last_step(false, Outcome::kStepLimit, 60, 0.0));
  tally.add(last_step(true, Outcome::kTarget, 30, 0.9));
  const EvalResult r = tally.result();
  EXPECT_EQ(r.episodes, 4);
  EXPECT_DOUBLE_EQ(r.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(r.std_error, std::sqrt(0.25 / 4));
  EXPECT_DOUBLE_EQ(r.spl, 1.4 / 4);
  EXPECT_DOUBLE_EQ(r.episode_length, 30.0);
  EXPECT_EQ(r.outcomes[static_cast<size_t>(Outcome::kTarget)], 2);
  EXPECT_EQ(r.outcomes[static_cast<size_t>(Outcome::kTwin)], 1);
  EXPECT_EQ(r.outcomes[static_cast<size_t>(Outcome::kNothing)], 0);
  EXPECT_EQ(r.outcomes[static_cast<size_t>(Outcome::kStepLimit)], 1);
  EXPECT_EQ(r.goal_room_entered, 0);  // a task without rooms
  EXPECT_EQ(r.rooms_entered, 0.0);
}

TEST(Evaluation, TallyCountsTheGoalsRoomAndMeansTheRoomsEntered) {
  EvalTally tally;
  for (const auto& [rooms, goal_room] : {std::pair{1, false}, {3, true}, {2, false}, {4, true}, {5, true}}) {
    StepOutput o = last_step(goal_room, goal_room ? Outcome::kTarget : Outcome::kStepLimit, 100, 0);
    o.info.rooms_entered = rooms;
    o.info.goal_room_entered = goal_room;
    tally.add(o);
  }
  const EvalResult r = tally.result();
  EXPECT_EQ(r.goal_room_entered, 3);
  EXPECT_DOUBLE_EQ(r.rooms_entered, 15.0 / 5);
}

TEST(Evaluation, OutcomesHaveTheirFileNames) {
  EXPECT_STREQ(outcome_name(Outcome::kTarget), "target");
  EXPECT_STREQ(outcome_name(Outcome::kTwin), "twin");
  EXPECT_STREQ(outcome_name(Outcome::kNothing), "nothing_in_reach");
  EXPECT_STREQ(outcome_name(Outcome::kStepLimit), "step_limit");
  EXPECT_STREQ(outcome_name(Outcome::kNone), "none");
}

// The 2D choice fills its outcome (3D: tests/sim/task3d/test_env_3d.cpp):
// the chosen half holds the target or its twin.
TEST(Evaluation, TheTwoDChoiceFillsItsOutcome) {
  TaskConfig task;
  set_task_config_value(&task, "distractors", "0:3");
  task.validate();
  std::unique_ptr<Env> env = task.make_env();
  int wins = 0;
  for (int64_t k = 0; k < 20; ++k) {
    env->reset(eval_episode_seed(0, k));
    const StepOutput o = env->step(static_cast<int>(k % 2));
    ASSERT_TRUE(o.done);
    EXPECT_EQ(o.info.outcome, o.info.success ? Outcome::kTarget : Outcome::kTwin);
    wins += o.info.success;
  }
  EXPECT_GT(wins, 0);
  EXPECT_LT(wins, 20);
}

}  // namespace
}  // namespace relnav
