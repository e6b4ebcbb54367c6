#include "sim/env/episode_loop.h"

#include <algorithm>
#include <stdexcept>

namespace relnav {

void play_episodes(BatchedEnv& envs, int64_t episodes, const std::function<uint64_t(int64_t)>& seed_of,
                   const EpisodeHooks& hooks) {
  if (!hooks.act) throw std::invalid_argument("play_episodes: no act callback");
  const int n = envs.size();
  std::vector<int> ids, live, still, acts, step_ids, step_acts;
  std::vector<uint64_t> seeds;
  for (int64_t start = 0; start < episodes; start += n) {
    const int m = static_cast<int>(std::min<int64_t>(n, episodes - start));
    ids.resize(static_cast<size_t>(m));
    seeds.resize(static_cast<size_t>(m));
    for (int j = 0; j < m; ++j) {
      ids[static_cast<size_t>(j)] = j;
      seeds[static_cast<size_t>(j)] = seed_of(start + j);
    }
    envs.reset(ids, seeds);
    if (hooks.on_start)
      for (int j = 0; j < m; ++j) hooks.on_start(j, start + j);
    live = ids;
    while (!live.empty()) {
      acts.assign(live.size(), kStopEpisode);
      hooks.act(live, &acts);
      if (acts.size() != live.size()) throw std::logic_error("play_episodes: act gave the wrong number of actions");
      step_ids.clear();
      step_acts.clear();
      for (size_t k = 0; k < live.size(); ++k)
        if (acts[k] != kStopEpisode) {
          step_ids.push_back(live[k]);
          step_acts.push_back(acts[k]);
        }
      envs.step(step_ids, step_acts);
      still.clear();
      for (size_t k = 0; k < step_ids.size(); ++k) {
        const int j = step_ids[k];
        const StepOutput& out = envs.output(j);
        if (hooks.on_step) hooks.on_step(j, start + j, step_acts[k], out);
        if (!out.done) still.push_back(j);
      }
      live.swap(still);
    }
  }
}

}  // namespace relnav
