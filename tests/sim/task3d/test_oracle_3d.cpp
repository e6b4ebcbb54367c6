#include "sim/task3d/oracle_3d.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace relnav {
namespace {

Env3DConfig config(const std::string& furniture = "random", int distractors = 4) {
  Env3DConfig c;
  c.scene.furniture = furniture;
  c.scene.num_distractors = distractors;
  return c;
}

TEST(Oracle3D, SolvesTheTaskWithGoodSpl) {
  Env3D env(config());
  Oracle3D oracle;
  int successes = 0, episodes = 0;
  double spl_sum = 0;
  for (uint64_t seed = 100; seed < 120; ++seed) {
    env.reset(seed);
    StepOutput out;
    float total = 0;
    do {
      out = env.step(oracle.act(env));
      total += out.reward;
    } while (!out.done);
    ++episodes;
    successes += out.info.success;
    spl_sum += out.info.spl;
    EXPECT_GE(out.info.path_length, 0.9 * out.info.shortest_path) << "seed " << seed;
    if (out.info.success) {
      // Shaping telescopes: the rewards add up to the start's geodesic distance.
      EXPECT_NEAR(total, 10.f - 0.01f * out.info.episode_steps + out.info.shortest_path, 1e-3) << "seed " << seed;
    } else {
      ADD_FAILURE() << "oracle failed seed " << seed << " (" << env.scene().goal.text << ", chose "
                    << env.chosen_id() << ") steps " << out.info.episode_steps << " target px "
                    << env.pixel_counts()[static_cast<size_t>(env.scene().target_id)] << " pos "
                    << env.agent().position[0] << "," << env.agent().position[1] << " yaw " << env.yaw_deg()
                    << " target " << env.world().body(env.scene().target_id).aabb.centre()[0] << ","
                    << env.world().body(env.scene().target_id).aabb.centre()[1] << ","
                    << env.world().body(env.scene().target_id).aabb.centre()[2];
    }
  }
  const double sr = double(successes) / episodes, mean_spl = spl_sum / episodes;
  std::printf("oracle: SR %.2f, SPL %.3f over %d episodes\n", sr, mean_spl, episodes);
  EXPECT_EQ(successes, episodes);
  EXPECT_GT(mean_spl, 0.5);
}

// Solvable by construction: the oracle, walking to each episode's witness,
// succeeds in every one of a few hundred episodes over every furniture kind
// and distractor count (at 64 x 64, where visibility is hardest).
TEST(Oracle3D, SolvesEveryEpisodeOverManySeeds) {
  int episodes = 0;
  for (const char* furniture : {"shelf", "cabinet", "table"})
    for (int distractors : {0, 4, 10}) {
      Env3DConfig c = config(furniture, distractors);
      c.scene.width = c.scene.height = 64;
      Env3D env(c);
      Oracle3D oracle;
      for (uint64_t seed = 1000; seed < 1024; ++seed) {
        env.reset(seed);
        StepOutput out;
        do out = env.step(oracle.act(env));
        while (!out.done);
        ++episodes;
        EXPECT_TRUE(out.info.success) << furniture << ", " << distractors << " distractors, seed " << seed << ": "
                                      << (out.truncated ? "step limit" : env.chosen_id() ? "chose the twin" : "nothing chosen");
      }
    }
  EXPECT_EQ(episodes, 216);
}

}  // namespace
}  // namespace relnav
