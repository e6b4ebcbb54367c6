#include "sim/env/batched_env.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>

#include "sim/env/episode_loop.h"
#include "sim/task2d/env_2d.h"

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

TEST(BatchedEnv, ManualResetUsesExplicitSeedsAndWaitsWhenDone) {
  BatchedEnv batch(3, factory_2d(5), 99, 2, kManualReset);
  batch.reset({2, 0}, {41, 42});
  Env2DConfig cfg;
  cfg.max_distractors = 5;
  cfg.dummy_types = {kCatTriangle, kCatStar};
  Env2D alone(cfg);
  EXPECT_EQ(batch.observation(2).rgb.data, alone.reset(41).rgb.data);
  EXPECT_EQ(batch.observation(0).rgb.data, alone.reset(42).rgb.data);
  EXPECT_EQ(batch.episode_seed(2), 41u);
  batch.step({2}, {1});
  EXPECT_TRUE(batch.output(2).done);
  EXPECT_EQ(batch.output(2).info.episode_seed, 41u);
  // No autoreset: the finished env keeps its episode and refuses another step.
  EXPECT_EQ(batch.episode_seed(2), 41u);
  EXPECT_THROW(batch.step({2}, {0}), std::logic_error);
  EXPECT_THROW(batch.step({3}, {0}), std::invalid_argument);
  EXPECT_THROW(batch.step({0, 0}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(batch.reset({0}, {1, 2}), std::invalid_argument);
}

// Seeds and successes of every episode play_episodes reports, in order.
std::vector<std::pair<uint64_t, bool>> play(int envs, int threads, int64_t episodes) {
  BatchedEnv batch(envs, factory_2d(10), 0, threads, kManualReset);
  std::vector<std::pair<uint64_t, bool>> seen;
  EpisodeHooks hooks;
  std::vector<int64_t> started;
  hooks.on_start = [&](int, int64_t k) { started.push_back(k); };
  hooks.act = [&](const std::vector<int>& live, std::vector<int>* actions) {
    for (size_t k = 0; k < live.size(); ++k)
      (*actions)[k] = static_cast<const Env2D&>(batch.env(live[k])).scene().correct_action();
  };
  hooks.on_step = [&](int, int64_t k, int, const StepOutput& out) {
    EXPECT_TRUE(out.done);
    EXPECT_EQ(out.info.episode_seed, 1000u + static_cast<uint64_t>(k));
    seen.emplace_back(out.info.episode_seed, out.info.success);
  };
  play_episodes(batch, episodes, [](int64_t k) { return 1000u + static_cast<uint64_t>(k); }, hooks);
  EXPECT_EQ(static_cast<int64_t>(started.size()), episodes);
  return seen;
}

TEST(EpisodeLoop, PlaysEveryEpisodeOnceInOrderWhateverTheBatchAndThreads) {
  const auto one = play(1, 1, 7);
  ASSERT_EQ(one.size(), 7u);
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].first, 1000u + k);
    EXPECT_TRUE(one[k].second);  // the correct action always wins
  }
  EXPECT_EQ(play(3, 2, 7), one);
  EXPECT_EQ(play(8, 2, 7), one);
}

TEST(EpisodeLoop, StopEndsAnEpisodeUnplayed) {
  BatchedEnv batch(2, factory_2d(0), 0, 1, kManualReset);
  int steps = 0;
  EpisodeHooks hooks;
  hooks.act = [](const std::vector<int>& live, std::vector<int>* actions) {
    for (size_t k = 0; k < live.size(); ++k) (*actions)[k] = live[k] == 0 ? kStopEpisode : 0;
  };
  hooks.on_step = [&](int env, int64_t, int, const StepOutput&) {
    EXPECT_EQ(env, 1);
    ++steps;
  };
  play_episodes(batch, 4, [](int64_t k) { return static_cast<uint64_t>(k); }, hooks);
  EXPECT_EQ(steps, 2);  // episodes 1 and 3; 0 and 2 stopped before a step
  EXPECT_THROW(play_episodes(batch, 1, [](int64_t) { return 0u; }, EpisodeHooks{}), std::invalid_argument);
}

TEST(BatchedEnv, StepOrRestartIsNextStepAutoreset) {
  // Next-step autoreset plays the same episodes as same-step autoreset, one
  // restart call later.
  BatchedEnv same(3, factory_2d(5), 42, 2);
  BatchedEnv next(3, factory_2d(5), 42, 2, kManualReset);
  same.reset();
  next.reset();
  const std::vector<int> actions = {0, 1, 0};
  for (int t = 0; t < 3; ++t) {
    same.step(actions);
    const auto& out = next.step_or_restart(actions, {0, 0, 0});
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(out[static_cast<size_t>(i)].done);  // 2D: one step per episode
    const auto& restarted = next.step_or_restart({9, 9, 9}, {1, 1, 1});  // actions ignored
    for (int i = 0; i < 3; ++i) {
      const StepOutput& r = restarted[static_cast<size_t>(i)];
      EXPECT_FALSE(r.done);
      EXPECT_EQ(r.reward, 0.f);
      EXPECT_EQ(r.info.episode_seed, same.episode_seed(i));
      EXPECT_EQ(next.episode_seed(i), same.episode_seed(i));
      EXPECT_TRUE(next.observation(i).rgb == same.observation(i).rgb);
    }
  }
  EXPECT_THROW(next.step_or_restart({0, 0}, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(next.step_or_restart({0, 0, 0}, {0}), std::invalid_argument);
}

TEST(BatchedEnv, ReseedEqualsAFreshBatch) {
  BatchedEnv a(4, factory_2d(5), 7, 2, kManualReset);
  a.reset();
  a.reseed({derive_seed(11, 0), derive_seed(11, 1), derive_seed(11, 2), derive_seed(11, 3)});
  a.reset();
  BatchedEnv b(4, factory_2d(5), 11, 1, kManualReset);
  b.reset();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(a.episode_seed(i), b.episode_seed(i));
  // Env 2 reseeded as env 0 of seed 5 plays env 0's episodes.
  a.reseed({1, 2, derive_seed(5, 0), 4});
  a.reset();
  BatchedEnv c(1, factory_2d(5), 5, 1);
  c.reset();
  EXPECT_EQ(a.episode_seed(2), c.episode_seed(0));
  EXPECT_NE(a.episode_seed(1), c.episode_seed(0));
  EXPECT_THROW(a.reseed({1}), std::invalid_argument);
}

TEST(BatchedEnv, AfterEachRunsOncePerEnvAndCall) {
  BatchedEnv batch(5, factory_2d(2), 1, 2, kManualReset);
  std::vector<std::atomic<int>> calls(5);
  batch.set_after_each([&](int i) { calls[static_cast<size_t>(i)]++; });
  batch.reset();
  batch.step_or_restart({0, 1, 0, 1, 0}, {0, 0, 0, 0, 0});
  batch.step_or_restart({0, 0, 0, 0, 0}, {1, 1, 1, 1, 1});
  batch.step_or_restart({0, 1, 0, 0, 0}, {0, 0, 1, 1, 1});
  for (int i = 0; i < 5; ++i) EXPECT_EQ(calls[static_cast<size_t>(i)].load(), 4);
}

}  // namespace
}  // namespace relnav
