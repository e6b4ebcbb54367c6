// The one episode engine for evaluation, recording and tools: plays a fixed
// list of episodes (episode k with seed seed_of(k)) on a BatchedEnv without
// autoreset, in waves of one episode per env, stepping only the envs still in
// an episode. Callbacks run on the calling thread, envs in ascending id order,
// so what they accumulate does not depend on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "sim/env/batched_env.h"

namespace relnav {

// An action that ends the env's episode where it is, unfinished (a user who
// quits, a script that ran out).
inline constexpr int kStopEpisode = -1;

struct EpisodeHooks {
  // After env `env` started episode `episode` (optional).
  std::function<void(int env, int64_t episode)> on_start;
  // One action per live env (ascending ids) into `actions`, or kStopEpisode.
  std::function<void(const std::vector<int>& live, std::vector<int>* actions)> act;
  // After each step of each live env (optional). `out.done` ends the episode.
  std::function<void(int env, int64_t episode, int action, const StepOutput& out)> on_step;
};

// The batch must have been made with autoreset off. Throws what the envs and
// the callbacks throw.
void play_episodes(BatchedEnv& envs, int64_t episodes, const std::function<uint64_t(int64_t)>& seed_of,
                   const EpisodeHooks& hooks);

}  // namespace relnav
