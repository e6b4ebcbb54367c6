#include "sim/batched_env.h"

#include <gtest/gtest.h>

#include <set>

#include "sim/env_2d.h"

namespace relnav {
namespace {

EnvFactory factory_2d(int max_distractors) {
  return [max_distractors](int) {
    Env2DConfig cfg;
    cfg.max_distractors = max_distractors;
    cfg.dummy_types = {kCatTriangle, kCatStar};
    return std::make_unique<Env2D>(cfg);
  };
}

// Hash of every observation the batch produces over a few steps.
std::vector<Observation> run(int threads) {
  BatchedEnv batch(7, factory_2d(30), 1234, threads);
  batch.reset();
  std::vector<Observation> seen;
  for (int t = 0; t < 4; ++t) {
    std::vector<int> actions(7);
    for (int i = 0; i < 7; ++i) actions[static_cast<size_t>(i)] = (i + t) % 2;
    batch.step(actions);
    for (int i = 0; i < 7; ++i) seen.push_back(batch.observation(i));
  }
  return seen;
}

TEST(BatchedEnv, ObservationsIdenticalAcrossThreadCounts) {
  const auto one = run(1);
  for (int threads : {2, 3}) {
    const auto many = run(threads);
    ASSERT_EQ(one.size(), many.size());
    for (size_t k = 0; k < one.size(); ++k) {
      EXPECT_TRUE(one[k].rgb == many[k].rgb) << "obs " << k << " threads " << threads;
      EXPECT_TRUE(one[k].graph == many[k].graph) << "obs " << k << " threads " << threads;
    }
  }
}

TEST(BatchedEnv, AutoResetsIntoFreshEpisodes) {
  BatchedEnv batch(4, factory_2d(0), 9, 2);
  batch.reset();
  std::set<uint64_t> seeds;
  for (int t = 0; t < 5; ++t) {
    const auto& out = batch.step({0, 1, 0, 1});
    for (const StepOutput& o : out) {
      EXPECT_TRUE(o.done);
      EXPECT_EQ(o.reward, o.info.success ? 1.f : 0.f);
      seeds.insert(o.info.episode_seed);
    }
  }
  EXPECT_EQ(seeds.size(), 20u);  // every env, every step: a new episode
}

TEST(BatchedEnv, RejectsWrongActionCount) {
  BatchedEnv batch(3, factory_2d(0), 0, 1);
  batch.reset();
  EXPECT_THROW(batch.step({0, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace relnav

namespace relnav {
namespace {

TEST(BatchedEnv, TrainingSeedsStayBelowTheEvaluationRange) {
  BatchedEnv batch(8, factory_2d(0), 77, 2);
  batch.reset();
  for (int t = 0; t < 50; ++t) {
    for (int i = 0; i < 8; ++i) ASSERT_LT(batch.episode_seed(i), kEvalSeedBase);
    batch.step(std::vector<int>(8, 0));
  }
}

TEST(BatchedEnv, RestoredStateReplaysTheSameEpisodes) {
  BatchedEnv a(5, factory_2d(10), 3, 2), b(5, factory_2d(10), 999, 1);
  a.reset();
  a.step(std::vector<int>(5, 1));
  b.reset();
  b.restore(a.state());
  for (int t = 0; t < 3; ++t) {
    for (int i = 0; i < 5; ++i) {
      ASSERT_EQ(a.episode_seed(i), b.episode_seed(i));
      ASSERT_TRUE(a.observation(i).rgb == b.observation(i).rgb);
    }
    a.step(std::vector<int>(5, 0));
    b.step(std::vector<int>(5, 0));
  }
  BatchedEnv c(4, factory_2d(0), 0, 1);
  EXPECT_THROW(c.restore(a.state()), std::invalid_argument);
}

}  // namespace
}  // namespace relnav
