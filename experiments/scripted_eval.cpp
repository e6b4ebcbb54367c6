#include "experiments/scripted_eval.h"

#include <algorithm>
#include <stdexcept>

#include "sim/env/episode_loop.h"
#include "sim/base/rng.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/oracle_3d.h"

namespace relnav::experiments {

ScriptedEvalResult evaluate_scripted_3d(const TaskConfig& task_in, const std::string& policy, int64_t episodes,
                                        uint64_t seed, int threads) {
  if (policy != "random" && policy != "oracle")
    throw std::invalid_argument("scripted policy must be random or oracle, got '" + policy + "'");
  if (episodes < 1) throw std::invalid_argument("evaluation needs at least one episode");
  if (threads < 1) throw std::invalid_argument("evaluation needs at least one thread");
  if (!task_in.has_navigation()) throw std::invalid_argument("the scripted policies play the 3d task");
  const TaskConfig task = task_in.for_evaluation();
  task.validate();
  const int n = static_cast<int>(std::min<int64_t>(task.eval_batch_envs(), episodes));
  BatchedEnv envs(n, [&task](int) { return task.make_env(); }, 0, std::min(n, threads), kManualReset);
  std::vector<Oracle3D> oracles(static_cast<size_t>(n));
  std::vector<Rng> rngs(static_cast<size_t>(n));
  ScriptedEvalResult r;
  EvalTally tally;
  const auto env3d = [&envs](int i) -> const Env3D& { return static_cast<const Env3D&>(envs.env(i)); };
  EpisodeHooks hooks;
  hooks.on_start = [&](int i, int64_t k) {
    oracles[static_cast<size_t>(i)] = Oracle3D();
    rngs[static_cast<size_t>(i)].reseed(derive_seed(seed, static_cast<uint64_t>(k)));
    r.redraws += env3d(i).scene().attempts - 1;
    for (const std::string& why : env3d(i).scene().rejections) r.unsolvable_redraws += why.rfind("unsolvable", 0) == 0;
  };
  // The oracle plans on the caller's thread (it renders through the env), env by env.
  hooks.act = [&](const std::vector<int>& live, std::vector<int>* acts) {
    for (size_t j = 0; j < live.size(); ++j) {
      const auto i = static_cast<size_t>(live[j]);
      (*acts)[j] = policy == "oracle" ? oracles[i].act(env3d(live[j]))
                                      : static_cast<int>(rngs[i].uniform_int(0, kActChoose));
    }
  };
  hooks.on_step = [&](int, int64_t k, int, const StepOutput& o) {
    if (!o.done) return;
    if (o.info.outcome != Outcome::kTarget)
      r.failures.push_back({k, o.info.episode_seed, o.info.outcome, o.info.episode_steps});
    tally.add(o);
  };
  play_episodes(envs, episodes, [seed](int64_t k) { return eval_episode_seed(seed, k); }, hooks);
  std::sort(r.failures.begin(), r.failures.end(),
            [](const ScriptedFailure& a, const ScriptedFailure& b) { return a.episode < b.episode; });
  r.eval = tally.result();
  return r;
}

}  // namespace relnav::experiments
