#include "policy/evaluate.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "sim/base/rng.h"
#include "sim/base/thread_pool.h"
#include "sim/env/batched_env.h"
#include "sim/env/episode_loop.h"

namespace relnav {

namespace {

// The policy's actions for the live envs; with memory, their states advance.
struct EvalPolicy {
  PolicyModel& model;
  bool sample;
  at::Generator gen;
  torch::Tensor memory;  // with memory: each env's state

  std::vector<int> act(const BatchedEnv& envs, const std::vector<int>& live) {
    std::vector<const Observation*> batch;
    for (int j : live) batch.push_back(&envs.observation(j));
    PolicyInput in = model->make_input(batch);
    torch::Tensor ids;
    if (memory.defined()) {
      ids = torch::tensor(std::vector<int64_t>(live.begin(), live.end()), torch::kInt64);
      in.memory = memory.index_select(0, ids);
    }
    const PolicyOutput out = model->forward(in);
    if (memory.defined()) memory.index_copy_(0, ids, out.memory);
    const auto a = sample ? torch::multinomial(torch::softmax(out.logits, -1), 1, true, gen).squeeze(1)
                          : out.logits.argmax(-1);
    const int64_t* ap = a.data_ptr<int64_t>();
    return std::vector<int>(ap, ap + live.size());
  }
};

}  // namespace

EvalResult evaluate(PolicyModel& model, const TrainConfig& train_cfg, int64_t episodes, uint64_t seed,
                    bool sample) {
  if (episodes < 1) throw std::invalid_argument("evaluation needs at least one episode");
  train_cfg.validate();
  const TaskConfig task = train_cfg.task.for_evaluation();
  torch::NoGradGuard ng;
  model->eval();
  const int n = static_cast<int>(std::min<int64_t>(task.eval_batch_envs(), episodes));
  BatchedEnv envs(n, [&task](int) { return task.make_env(); }, 0, std::min(n, num_cores()), kManualReset);
  EvalPolicy policy{model, sample, at::make_generator<at::CPUGeneratorImpl>(derive_seed(seed, 11)),
                    model->initial_memory(n)};
  EvalTally tally;
  EpisodeHooks hooks;
  hooks.on_start = [&](int i, int64_t) {
    if (policy.memory.defined()) policy.memory[i].zero_();
  };
  hooks.act = [&](const std::vector<int>& live, std::vector<int>* acts) { *acts = policy.act(envs, live); };
  hooks.on_step = [&](int, int64_t, int, const StepOutput& o) {
    if (o.done) tally.add(o);
  };
  play_episodes(envs, episodes, [seed](int64_t k) { return eval_episode_seed(seed, k); }, hooks);
  return tally.result();
}

}  // namespace relnav
