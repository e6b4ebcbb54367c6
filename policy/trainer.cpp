#include "policy/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "policy/resume_state.h"
#include "sim/base/file_io.h"
#include "sim/base/thread_pool.h"
#include "sim/env/batched_env.h"

namespace relnav {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string human(double x) {
  char buf[32];
  if (x >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2fM", x / 1e6);
  else if (x >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1fk", x / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

std::string duration(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

// Log-probabilities and entropy of the categorical policy.
struct Dist {
  torch::Tensor logp;  // [B, A]
  torch::Tensor log_prob(const torch::Tensor& a) const { return logp.gather(1, a.unsqueeze(1)).squeeze(1); }
  torch::Tensor entropy() const { return -(logp.exp() * logp).sum(-1); }
};

// The rows [lo, hi) of part s when n rows are cut into k parts as evenly as possible.
std::pair<int64_t, int64_t> part_bounds(int64_t n, int k, int s) { return {n * s / k, n * (s + 1) / k}; }

// fn(s) for each part s on the pool's threads, one LibTorch thread each.
void for_each_part(ThreadPool& pool, int parts, const std::function<void(int)>& fn) {
  pool.parallel_for(parts, [&](int begin, int end) {
    use_one_torch_thread_here();
    for (int s = begin; s < end; ++s) fn(s);
  });
}

// fn(lo, hi) over n rows cut into `shards` parts: one part runs on the calling
// thread, several side by side on the pool. The results come in part order,
// so they never depend on the threads. Both the rollout's forward passes and
// the PPO minibatches are sharded through here.
template <typename Fn>
auto in_parts(ThreadPool& pool, int shards, int64_t n, Fn fn) {
  std::vector<decltype(fn(int64_t{0}, int64_t{0}))> out(static_cast<size_t>(shards));
  if (shards == 1) {
    out[0] = fn(0, n);
    return out;
  }
  for_each_part(pool, shards, [&](int s) {
    const auto [lo, hi] = part_bounds(n, shards, s);
    out[static_cast<size_t>(s)] = fn(lo, hi);
  });
  return out;
}

// Logits, values and recurrent states of parts, one after the other.
PolicyOutput concat(const std::vector<PolicyOutput>& parts) {
  if (parts.size() == 1) return parts[0];
  std::vector<torch::Tensor> logits, values, memory;
  for (const PolicyOutput& p : parts) {
    logits.push_back(p.logits);
    values.push_back(p.value);
    if (p.memory.defined()) memory.push_back(p.memory);
  }
  PolicyOutput out;
  out.logits = torch::cat(logits);
  out.value = torch::cat(values);
  if (!memory.empty()) out.memory = torch::cat(memory);
  return out;
}

void set_lr(torch::optim::Adam& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

// One update's samples, [T, N] (step-major; row t * N + i of `obs`).
struct Rollout {
  std::vector<Observation> obs;
  torch::Tensor actions, logprobs, values, rewards, dones;
  torch::Tensor starts;   // with memory: step t begins an episode
  torch::Tensor memory0;  // with memory: the states before step 0
};

// The rollout flattened for the PPO epochs, [T * N].
struct Batch {
  torch::Tensor advantages, returns, values, logprobs, actions;
};

// A minibatch part: its rows of the batch and the model's outputs on them.
struct MinibatchPart {
  torch::Tensor rows;
  PolicyOutput out;
};

// This update's statistics, pooled over workers.
struct Pooled {
  double new_episodes = 0, success_rate = 0, spl = 0;
  bool stop = false;  // some worker was asked to stop
};

// Where an update's wall time went (metrics.csv's timing columns).
struct UpdateTimes {
  double env_s = 0, infer_s = 0, learn_s = 0, comm_s = 0;
};

const char* const kMetricsHeader =
    "update,env_steps,episodes,success_rate,spl,policy_loss,value_loss,entropy,approx_kl,clipfrac,lr,"
    "env_s,infer_s,learn_s,comm_s,steps_per_s,wall_s\n";

// One worker's training: the setup in the constructor, then an update at a
// time as named steps (collect a rollout, compute advantages, run the PPO
// epochs, pool statistics, log and save).
class Trainer {
 public:
  Trainer(const TrainConfig& cfg, const TrainOptions& opts);
  TrainResult run();

 private:
  static std::unique_ptr<ProcessGroup> validate_and_join(const TrainConfig& cfg, const TrainOptions& opts);
  static int threads_for(const TrainConfig& cfg, const TrainOptions& opts);
  void build_model();
  void make_envs();
  void resume(nlohmann::json* saved_memory);
  void init_memory(const nlohmann::json& saved_memory);
  void open_metrics();
  void allocate_rollout();

  PolicyOutput forward_envs(const std::vector<const Observation*>& obs);
  void collect_rollout(UpdateTimes* times, int64_t* new_episodes);
  void record_step(int t, const std::vector<StepOutput>& res, int64_t* new_episodes);
  Batch compute_advantages();
  PpoLoss run_ppo_epochs(const Batch& batch);
  PpoLoss ppo_minibatch(const torch::Tensor& ids, const Batch& batch);
  MinibatchPart forward_minibatch(const torch::Tensor& ids);
  void backward_into_parts(const std::vector<MinibatchPart>& parts, const PolicyOutput& joined);
  Pooled pool_statistics(int64_t new_episodes, bool last_update);
  void write_metrics_row(int64_t update, const Pooled& p, const PpoLoss& loss, double lr, const UpdateTimes& t,
                         double sps, double wall);
  void save_marks();
  void print_progress(const Pooled& p, double sps, double wall, bool last_update);
  void save_resume_point();
  void check_weights_agree(uint64_t digest);
  CheckpointMeta meta() const;
  int64_t next_mark(int64_t every) const { return every > 0 ? (counters_.env_steps / every + 1) * every : 0; }

  const TrainConfig& cfg_;
  const TrainOptions& opts_;
  std::unique_ptr<ProcessGroup> pg_;
  const int world_size_, rank_;
  const bool lead_;  // the worker that writes out_dir
  const int threads_;
  ThreadPool shard_pool_;
  const fs::path ck_path_, metrics_path_;
  const int num_envs_, num_steps_;
  int64_t batch_rows_ = 0, num_updates_ = 0;  // batch_rows_: per worker
  PolicyModel model_{nullptr};
  at::Generator gen_;
  std::unique_ptr<BatchedEnv> envs_;
  TrainCounters counters_;
  SuccessWindow window_;
  // With memory: each env's recurrent state, and which envs stand at an
  // episode's first observation (their state is zeroed before the step).
  torch::Tensor memory_, starts_now_;
  std::unique_ptr<torch::optim::Adam> opt_;
  std::ofstream metrics_;
  Rollout rollout_;
  std::vector<int> step_actions_;
  int64_t gathers_ = 0;  // names each gather's store keys
  int64_t next_snapshot_ = 0, next_checkpoint_ = 0;
  Clock::time_point t0_, last_print_;
  double wall_before_ = 0;
};

// The process group of a DD-PPO worker (nullptr alone), once the settings are checked.
std::unique_ptr<ProcessGroup> Trainer::validate_and_join(const TrainConfig& cfg, const TrainOptions& opts) {
  cfg.validate();
  opts.dist.validate();
  return opts.dist.enabled() ? std::make_unique<ProcessGroup>(opts.dist) : nullptr;
}

int Trainer::threads_for(const TrainConfig& cfg, const TrainOptions& opts) {
  // Workers on one machine share its cores.
  return opts.dist.enabled() && cfg.threads == 0 ? std::max(1, num_cores() / opts.dist.local_world_size)
                                                 : cfg.threads;
}

Trainer::Trainer(const TrainConfig& cfg, const TrainOptions& opts)
    : cfg_(cfg),
      opts_(opts),
      pg_(validate_and_join(cfg, opts)),
      world_size_(opts.dist.world_size),
      rank_(opts.dist.rank),
      lead_(rank_ == 0),
      threads_(threads_for(cfg, opts)),
      // Shards run on the threads, one LibTorch thread each.
      shard_pool_(cfg.shards > 1 ? std::min(cfg.shards, threads_ > 0 ? threads_ : num_cores()) : 1),
      ck_path_(opts.out_dir / "checkpoint.pt"),
      metrics_path_(opts.out_dir / "metrics.csv"),
      num_envs_(cfg.num_envs),
      num_steps_(cfg.num_steps),
      window_(cfg.sr_window) {
  set_torch_threads(cfg.shards > 1 ? 1 : threads_);
  build_model();
  if (lead_) {
    ensure_writable_dir(opts.out_dir);
    if (opts.claim_out_dir) opts.claim_out_dir();
  }
  // Every worker holds the same generator and draws the same shapes from it,
  // so its state in checkpoint.pt serves them all.
  gen_ = at::make_generator<at::CPUGeneratorImpl>(derive_seed(cfg.seed, 7));
  make_envs();
  nlohmann::json saved_memory;  // a resumed run's recurrent state
  if (opts.resume) resume(&saved_memory);
  init_memory(saved_memory);
  if (pg_) broadcast_weights(*pg_, model_);
  opt_ = std::make_unique<torch::optim::Adam>(model_->parameters(), torch::optim::AdamOptions(cfg.lr).eps(1e-5));
  if (opts.resume) load_optimizer_state(ck_path_, opt_.get());
  if (lead_) write_file_atomic(opts.out_dir / "config.json", config_to_json(cfg).dump(2) + "\n");
  batch_rows_ = cfg.batch_size();
  num_updates_ = (cfg.steps + batch_rows_ * world_size_ - 1) / (batch_rows_ * world_size_);
  open_metrics();
  allocate_rollout();
  next_snapshot_ = next_mark(cfg.snapshot_every);
  next_checkpoint_ = next_mark(cfg.checkpoint_every);
  if (lead_ && cfg.snapshot_every > 0) fs::create_directories(opts.out_dir / "snapshots");
}

void Trainer::build_model() {
  // The global generator: workers sharing a process initialise in turn.
  static std::mutex init_mutex;
  std::lock_guard<std::mutex> lock(init_mutex);
  torch::manual_seed(cfg_.seed);
  // Built before the folder exists: a model over the size budget is refused there.
  if (!opts_.resume) model_ = relnav::build_model(cfg_);
}

void Trainer::make_envs() {
  // Alone, the envs step on every core; a worker keeps to its share.
  const int env_threads = std::min(num_envs_, pg_ ? threads_ : num_cores());
  const TaskConfig& task = cfg_.task;
  envs_ = std::make_unique<BatchedEnv>(num_envs_, [&task](int) { return task.make_env(); },
                                       derive_seed(cfg_.seed, 1), env_threads);
  if (rank_ > 0) {
    std::vector<uint64_t> rng_seeds(static_cast<size_t>(num_envs_));
    for (int i = 0; i < num_envs_; ++i)
      rng_seeds[static_cast<size_t>(i)] =
          derive_seed(derive_seed(cfg_.seed, 1), static_cast<uint64_t>(rank_) * num_envs_ + i);
    envs_->reseed(rng_seeds);
  }
  envs_->reset();
}

void Trainer::resume(nlohmann::json* saved_memory) {
  const std::string run = "cannot resume " + opts_.out_dir.string();
  LoadedCheckpoint ck = load_checkpoint(ck_path_);
  if (!same_run_config(ck.meta.config, cfg_))
    throw std::invalid_argument(run + ": its checkpoint.pt was trained with another config");
  const int saved_world = ck.meta.extra.value("world_size", 1);
  if (saved_world != world_size_)
    throw std::invalid_argument(run + ": its checkpoint.pt was written by " + std::to_string(saved_world) +
                                " worker(s), this run has " + std::to_string(world_size_));
  // One worker's state: its envs, SR window and recurrent state.
  const nlohmann::json& extra = ck.meta.extra;
  const bool per_worker = world_size_ > 1 && extra.contains("workers") && extra.at("workers").is_array() &&
                          static_cast<int>(extra.at("workers").size()) == world_size_;
  if (world_size_ > 1 && !per_worker) throw std::runtime_error(run + ": checkpoint.pt holds no state per worker");
  const nlohmann::json& mine = per_worker ? extra.at("workers").at(static_cast<size_t>(rank_)) : extra;
  if (!ck.generator_state.defined() || !mine.contains("envs") || !mine.contains("window"))
    throw std::runtime_error(run + ": checkpoint.pt holds no resume state");
  model_ = ck.model;
  gen_.set_state(ck.generator_state);
  envs_->restore(env_state_from_json(mine.at("envs")));
  window_.restore(mine);
  counters_ = ck.meta.counters;
  if (mine.contains("memory")) *saved_memory = mine.at("memory");
}

void Trainer::init_memory(const nlohmann::json& saved_memory) {
  memory_ = model_->initial_memory(num_envs_);
  starts_now_ = torch::ones({num_envs_});
  if (!model_->has_memory() || !opts_.resume) return;
  const std::string run = "cannot resume " + opts_.out_dir.string();
  if (saved_memory.is_null()) throw std::runtime_error(run + ": checkpoint.pt holds no recurrent state");
  memory_ = tensor_from_bits(saved_memory);
  if (memory_.sizes() != model_->initial_memory(num_envs_).sizes())
    throw std::runtime_error(run + ": recurrent state of the wrong size");
  for (int i = 0; i < num_envs_; ++i) starts_now_[i] = envs_->episode_step(i) == 0 ? 1.f : 0.f;
}

void Trainer::open_metrics() {
  if (!lead_) return;
  if (opts_.resume)  // the rows up to the checkpoint; later ones are redone
    write_file_atomic(metrics_path_, metrics_rows_upto(metrics_path_, kMetricsHeader, counters_.updates));
  else
    write_file_atomic(metrics_path_, std::string(kMetricsHeader));
  metrics_.open(metrics_path_, std::ios::app);
  if (!metrics_) throw std::runtime_error("cannot write " + metrics_path_.string());
}

void Trainer::allocate_rollout() {
  const int T = num_steps_, N = num_envs_;
  rollout_.obs.resize(static_cast<size_t>(batch_rows_));
  rollout_.actions = torch::zeros({T, N}, torch::kInt64);
  rollout_.logprobs = torch::zeros({T, N});
  rollout_.values = torch::zeros({T, N});
  rollout_.rewards = torch::zeros({T, N});
  rollout_.dones = torch::zeros({T, N});
  rollout_.starts = torch::zeros({T, N});
  step_actions_.resize(static_cast<size_t>(N));
}

// The policy on the envs' observations now, in `shards` parts side by side.
PolicyOutput Trainer::forward_envs(const std::vector<const Observation*>& obs) {
  return concat(in_parts(shard_pool_, cfg_.shards, static_cast<int64_t>(obs.size()), [&](int64_t lo, int64_t hi) {
    torch::NoGradGuard ng;  // grad mode is per thread
    const std::vector<const Observation*> mine(obs.begin() + lo, obs.begin() + hi);
    PolicyInput in = model_->make_input(mine);
    if (memory_.defined()) in.memory = memory_.slice(0, lo, hi);  // without memory it is ignored, as are the starts
    return model_->forward_sequence(in, 1, starts_now_.slice(0, lo, hi).unsqueeze(0));
  }));
}

void Trainer::collect_rollout(UpdateTimes* times, int64_t* new_episodes) {
  const int N = num_envs_;
  Rollout& r = rollout_;
  if (memory_.defined()) r.memory0 = memory_.clone();
  for (int t = 0; t < num_steps_; ++t) {
    const auto obs = envs_->observations();
    for (int i = 0; i < N; ++i) r.obs[static_cast<size_t>(t * N + i)] = *obs[static_cast<size_t>(i)];
    {
      torch::NoGradGuard ng;
      r.starts[t] = starts_now_;
      const PolicyOutput out = forward_envs(obs);
      memory_ = out.memory;
      const Dist d{torch::log_softmax(out.logits, -1)};
      // One uniform draw per global env, inverted through the env's CDF: the
      // actions do not depend on how the envs are split across workers.
      const auto u = torch::rand({int64_t{N} * world_size_}, gen_).slice(0, int64_t{rank_} * N, int64_t{rank_ + 1} * N);
      const auto a = (d.logp.exp().cumsum(1) < u.unsqueeze(1)).sum(1).clamp_max(d.logp.size(1) - 1);
      r.actions[t] = a;
      r.logprobs[t] = d.log_prob(a);
      r.values[t] = out.value;
      const int64_t* ap = a.data_ptr<int64_t>();
      for (int i = 0; i < N; ++i) step_actions_[static_cast<size_t>(i)] = static_cast<int>(ap[i]);
    }
    const auto t_env = Clock::now();
    const auto& res = envs_->step(step_actions_);
    times->env_s += seconds_since(t_env);
    record_step(t, res, new_episodes);
    counters_.env_steps += int64_t{N} * world_size_;
  }
}

// Rewards, episode ends and the success window of step t.
void Trainer::record_step(int t, const std::vector<StepOutput>& res, int64_t* new_episodes) {
  auto rewards = rollout_.rewards.accessor<float, 2>();
  auto dones = rollout_.dones.accessor<float, 2>();
  for (int i = 0; i < num_envs_; ++i) {
    const StepOutput& o = res[static_cast<size_t>(i)];
    rewards[t][i] = o.reward;
    dones[t][i] = o.done ? 1.f : 0.f;
    starts_now_[i] = dones[t][i];
    if (!o.done) continue;
    ++*new_episodes;
    window_.add(o.info.success, static_cast<float>(o.info.spl));
  }
}

Batch Trainer::compute_advantages() {
  const Rollout& r = rollout_;
  torch::Tensor next_value;
  if (r.dones[num_steps_ - 1].min().item<float>() == 1.f) {
    next_value = torch::zeros({num_envs_});  // every episode just ended: nothing to bootstrap
  } else {
    torch::NoGradGuard ng;
    next_value = forward_envs(envs_->observations()).value;
  }
  const auto adv = compute_gae(r.rewards, r.values, r.dones, next_value, cfg_.ppo.gamma, cfg_.ppo.gae_lambda);
  return {adv.reshape({-1}), (adv + r.values).reshape({-1}), r.values.reshape({-1}), r.logprobs.reshape({-1}),
          r.actions.reshape({-1})};
}

PpoLoss Trainer::run_ppo_epochs(const Batch& batch) {
  model_->train();
  PpoLoss last;
  // With memory a minibatch is whole env sequences (ppo_atari_lstm.py);
  // without, rows of the batch.
  const bool sequences = memory_.defined();
  const int64_t total = sequences ? num_envs_ : batch_rows_;
  const int64_t step = total / cfg_.num_minibatches;
  for (int epoch = 0; epoch < cfg_.update_epochs; ++epoch) {
    const auto perm = torch::randperm(total, gen_, torch::kInt64);
    for (int64_t start = 0; start + step <= total; start += step)
      last = ppo_minibatch(perm.slice(0, start, start + step), batch);
  }
  return last;
}

// ids: envs with memory, batch rows without. Returns the part's rows (with
// memory the rows t * N + e of its envs e, t-major) and the outputs on them.
MinibatchPart Trainer::forward_minibatch(const torch::Tensor& ids) {
  MinibatchPart part;
  if (!memory_.defined()) {
    part.rows = ids;
  } else {
    const int N = num_envs_;
    part.rows = (torch::arange(num_steps_, torch::kInt64).unsqueeze(1) * N + ids.unsqueeze(0)).reshape({-1});
  }
  std::vector<const Observation*> obs;
  const int64_t* rp = part.rows.data_ptr<int64_t>();
  for (int64_t k = 0; k < part.rows.numel(); ++k) obs.push_back(&rollout_.obs[static_cast<size_t>(rp[k])]);
  PolicyInput in = model_->make_input(obs);
  if (!memory_.defined()) {
    part.out = model_->forward(in);
  } else {
    in.memory = rollout_.memory0.index_select(0, ids);
    part.out = model_->forward_sequence(in, num_steps_, rollout_.starts.index_select(1, ids));
  }
  return part;
}

PpoLoss Trainer::ppo_minibatch(const torch::Tensor& ids, const Batch& batch) {
  const std::vector<MinibatchPart> parts = in_parts(shard_pool_, cfg_.shards, ids.size(0), [&](int64_t lo, int64_t hi) {
    torch::AutoGradMode grad_on(true);
    return forward_minibatch(ids.slice(0, lo, hi));
  });
  torch::Tensor rows;
  PolicyOutput out;
  if (parts.size() == 1) {
    rows = parts[0].rows;
    out = parts[0].out;
  } else {
    std::vector<torch::Tensor> part_rows;
    std::vector<PolicyOutput> part_outs;
    for (const MinibatchPart& p : parts) {
      part_rows.push_back(p.rows);
      part_outs.push_back(p.out);
    }
    rows = torch::cat(part_rows);
    // The loss sees the whole minibatch, as unsharded (advantages are
    // normalised over it); its gradient then enters each part's graph at
    // that part's outputs.
    const PolicyOutput joined = concat(part_outs);
    out.logits = joined.logits.detach().requires_grad_(true);
    out.value = joined.value.detach().requires_grad_(true);
  }
  const Dist d{torch::log_softmax(out.logits, -1)};
  const auto pick = [&rows](const torch::Tensor& t) { return t.index_select(0, rows); };
  PpoLoss loss = ppo_loss(d.log_prob(pick(batch.actions)), pick(batch.logprobs), pick(batch.advantages), out.value,
                          pick(batch.values), pick(batch.returns), d.entropy(), cfg_.ppo);
  opt_->zero_grad();
  loss.loss.backward();
  if (parts.size() > 1) backward_into_parts(parts, out);
  if (pg_) average_gradients(*pg_, model_);
  torch::nn::utils::clip_grad_norm_(model_->parameters(), cfg_.ppo.max_grad_norm);
  opt_->step();
  return loss;
}

// The gradient at the joined outputs carried into each part's graph side by
// side, then summed into the parameters in part order.
void Trainer::backward_into_parts(const std::vector<MinibatchPart>& parts, const PolicyOutput& joined) {
  const std::vector<torch::Tensor> params = model_->parameters();
  std::vector<std::vector<torch::Tensor>> grads(parts.size());
  std::vector<int64_t> offset(parts.size() + 1, 0);
  for (size_t s = 0; s < parts.size(); ++s) offset[s + 1] = offset[s] + parts[s].out.value.size(0);
  for_each_part(shard_pool_, static_cast<int>(parts.size()), [&](int si) {
    const auto s = static_cast<size_t>(si);
    grads[s] = torch::autograd::grad({parts[s].out.logits, parts[s].out.value}, params,
                                     {joined.logits.grad().slice(0, offset[s], offset[s + 1]),
                                      joined.value.grad().slice(0, offset[s], offset[s + 1])},
                                     /*retain_graph=*/false, /*create_graph=*/false, /*allow_unused=*/true);
  });
  // Summed in part order, whichever thread finished first.
  for (size_t i = 0; i < params.size(); ++i) {
    torch::Tensor sum;
    for (const auto& g : grads)
      if (g[i].defined()) sum = sum.defined() ? sum + g[i] : g[i];
    if (sum.defined()) params[i].mutable_grad() = sum;
  }
}

Pooled Trainer::pool_statistics(int64_t new_episodes, bool last_update) {
  double sums[6] = {static_cast<double>(new_episodes),
                    static_cast<double>(window_.hits()),
                    static_cast<double>(window_.size()),
                    window_.spl_sum(),
                    static_cast<double>(window_.spl_size()),
                    !last_update && opts_.should_stop && opts_.should_stop() ? 1.0 : 0.0};
  if (pg_) {
    torch::Tensor t = torch::from_blob(sums, {6}, torch::kDouble);
    pg_->allreduce_sum(t, "the update's statistics");
  }
  Pooled p;
  p.new_episodes = sums[0];
  p.success_rate = sums[2] > 0 ? sums[1] / sums[2] : 0.0;
  p.spl = sums[4] > 0 ? sums[3] / sums[4] : 0.0;
  p.stop = sums[5] > 0;
  return p;
}

void Trainer::write_metrics_row(int64_t update, const Pooled& p, const PpoLoss& loss, double lr,
                                const UpdateTimes& t, double sps, double wall) {
  if (!lead_) return;
  metrics_ << update << ',' << counters_.env_steps << ',' << counters_.episodes << ',' << p.success_rate << ','
           << p.spl << ',' << loss.pg_loss.item<double>() << ',' << loss.v_loss.item<double>() << ','
           << loss.entropy.item<double>() << ',' << loss.approx_kl.item<double>() << ','
           << loss.clipfrac.item<double>() << ',' << lr << ',' << t.env_s << ',' << t.infer_s << ',' << t.learn_s
           << ',' << t.comm_s << ',' << sps << ',' << wall << '\n';
  metrics_.flush();
  if (!metrics_) throw std::runtime_error("cannot write " + metrics_path_.string());
}

CheckpointMeta Trainer::meta() const {
  CheckpointMeta m;
  m.config = cfg_;
  m.counters = counters_;
  return m;
}

// The snapshot and the resume point whose env-step marks this update passed.
void Trainer::save_marks() {
  if (cfg_.snapshot_every > 0 && counters_.env_steps >= next_snapshot_) {
    if (lead_)
      save_checkpoint(opts_.out_dir / "snapshots" / ("step_" + std::to_string(counters_.env_steps) + ".pt"), model_,
                      nullptr, torch::Tensor(), meta());
    next_snapshot_ = next_mark(cfg_.snapshot_every);
  }
  if (cfg_.checkpoint_every > 0 && counters_.env_steps >= next_checkpoint_) {
    save_resume_point();
    next_checkpoint_ = next_mark(cfg_.checkpoint_every);
  }
}

void Trainer::print_progress(const Pooled& p, double sps, double wall, bool last_update) {
  if (!opts_.progress || !lead_) return;
  const bool tty = ::isatty(STDERR_FILENO);
  const auto now = Clock::now();
  if (!last_update && std::chrono::duration<double>(now - last_print_).count() < (tty ? 1.0 : 15.0)) return;
  last_print_ = now;
  const int64_t planned = num_updates_ * batch_rows_ * world_size_;
  const double eta = (std::min(cfg_.steps, planned) - counters_.env_steps) / std::max(sps, 1e-9);
  const std::string workers = world_size_ > 1 ? " x" + std::to_string(world_size_) + " workers" : "";
  std::fprintf(stderr, "%s[train %s%s] %s/%s steps  SR %.3f  %s steps/s  elapsed %s  ETA %s%s", tty ? "\r" : "",
               cfg_.model.c_str(), workers.c_str(), human(counters_.env_steps).c_str(),
               human(static_cast<double>(planned)).c_str(), p.success_rate, human(sps).c_str(),
               duration(wall).c_str(), duration(eta).c_str(), tty && !last_update ? "   " : "\n");
}

void Trainer::save_resume_point() {
  nlohmann::json mine = window_.to_json();
  mine["envs"] = env_state_to_json(envs_->state());
  if (memory_.defined()) mine["memory"] = tensor_bits(memory_);
  std::vector<std::string> all;
  if (pg_) all = pg_->gather(mine.dump(), "worker_state/" + std::to_string(++gathers_));
  if (!lead_) return;
  CheckpointMeta m = meta();
  for (const auto& kv : mine.items()) m.extra[kv.key()] = kv.value();  // rank 0's, where a single run keeps it
  if (pg_) {
    m.extra["world_size"] = world_size_;
    m.extra["workers"] = nlohmann::json::array();
    for (const std::string& state : all) m.extra["workers"].push_back(nlohmann::json::parse(state));
  }
  save_checkpoint(ck_path_, model_, opt_.get(), gen_.get_state(), m);
}

// Equal on every worker iff each byte has zero variance over the workers
// ((sum x)^2 == W sum x^2); the sums stay exact in doubles.
void Trainer::check_weights_agree(uint64_t digest) {
  if (!pg_) return;
  double pieces[16];
  for (int k = 0; k < 8; ++k) {
    const double x = static_cast<double>((digest >> (8 * k)) & 0xff);
    pieces[k] = x;
    pieces[8 + k] = x * x;
  }
  torch::Tensor t = torch::from_blob(pieces, {16}, torch::kDouble);
  pg_->allreduce_sum(t, "the weight digests");
  for (int k = 0; k < 8; ++k)
    if (pieces[k] * pieces[k] != world_size_ * pieces[8 + k])
      throw std::runtime_error("distributed training, worker " + std::to_string(rank_) + " of " +
                               std::to_string(world_size_) + ": the workers' weights differ at the end of training");
}

TrainResult Trainer::run() {
  TrainResult result;
  result.window_success_rate = window_.success_rate();
  t0_ = last_print_ = Clock::now();
  wall_before_ = counters_.wall_seconds;
  for (int64_t update = counters_.updates + 1; update <= num_updates_; ++update) {
    const double lr =
        cfg_.anneal_lr ? cfg_.lr * (1.0 - static_cast<double>(update - 1) / num_updates_) : cfg_.lr;
    set_lr(*opt_, lr);
    model_->eval();
    UpdateTimes times;
    int64_t new_episodes = 0;
    const auto t_rollout = Clock::now();
    const double comm_before = pg_ ? pg_->collective_seconds() : 0.0;
    collect_rollout(&times, &new_episodes);
    const Batch batch = compute_advantages();
    const auto t_learn = Clock::now();
    times.infer_s = std::chrono::duration<double>(t_learn - t_rollout).count() - times.env_s;
    const PpoLoss loss = run_ppo_epochs(batch);
    check_update_finite(loss.loss, model_, update, ck_path_);
    counters_.updates = update;
    const bool last_update = update == num_updates_;
    const Pooled pooled = pool_statistics(new_episodes, last_update);
    counters_.episodes += static_cast<int64_t>(pooled.new_episodes);
    times.learn_s = seconds_since(t_learn);
    times.comm_s = pg_ ? pg_->collective_seconds() - comm_before : 0.0;
    const double wall = wall_before_ + seconds_since(t0_);
    counters_.wall_seconds = wall;
    const double sps = counters_.env_steps / std::max(wall, 1e-9);  // over the whole run, resumes included
    write_metrics_row(update, pooled, loss, lr, times, sps, wall);
    save_marks();
    print_progress(pooled, sps, wall, last_update);
    result.window_success_rate = pooled.success_rate;
    if (pooled.stop) {
      if (opts_.progress && lead_ && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
      result.stopped = true;
      break;
    }
  }
  save_resume_point();
  result.counters = counters_;
  result.workers = world_size_;
  result.weights_digest = weights_digest(model_);
  check_weights_agree(result.weights_digest);
  return result;
}

}  // namespace

void check_update_finite(const torch::Tensor& loss, PolicyModel& model, int64_t update, const fs::path& ck_path) {
  if (!std::isfinite(loss.item<double>()) || !non_finite_weight(model).empty())
    throw std::runtime_error("training diverged at update " + std::to_string(update) +
                             " (a loss or weight became NaN or infinite; lower lr): " +
                             (fs::exists(ck_path) ? ck_path.string() + " holds the last good state"
                                                  : std::string("no checkpoint was written yet")));
}

TrainResult train(const TrainConfig& cfg, const TrainOptions& opts) { return Trainer(cfg, opts).run(); }

}  // namespace relnav
