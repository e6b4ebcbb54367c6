#include "policy/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "sim/env/batched_env.h"
#include "sim/env/episode_loop.h"
#include "sim/task2d/env_2d.h"
#include "sim/task3d/env_3d.h"
#include "sim/io/file_io.h"
#include "sim/env/thread_pool.h"
#include "policy/torch_runtime.h"

namespace relnav {

namespace fs = std::filesystem;

void EvalTally::add(const StepOutput& last) {
  ++episodes;
  wins += last.info.success;
  spl += last.info.spl;
  steps += last.info.episode_steps;
}

EvalResult EvalTally::result() const {
  EvalResult r;
  r.episodes = episodes;
  r.outcomes = outcomes;
  if (episodes == 0) return r;
  const double n = static_cast<double>(episodes);
  r.success_rate = static_cast<double>(wins) / n;
  r.std_error = std::sqrt(r.success_rate * (1 - r.success_rate) / n);
  r.spl = spl / n;
  r.episode_length = static_cast<double>(steps) / n;
  return r;
}

uint64_t eval_episode_seed(uint64_t seed, int64_t k) {
  if (seed >= (1ull << 31)) throw std::invalid_argument("evaluation seed must be below 2^31");
  if (k < 0 || k >= (1ll << 32)) throw std::invalid_argument("evaluation episode index out of range");
  return kEvalSeedBase + (seed << 32) + static_cast<uint64_t>(k);
}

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

// Logits, values and recurrent states of parts, one after the other.
PolicyOutput concat(const std::vector<PolicyOutput>& parts) {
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

// The rollout's forward pass over the envs' observations, in `shards` parts
// side by side.
PolicyOutput rollout_forward(PolicyModel& model, const std::vector<const Observation*>& obs,
                             const torch::Tensor& memory, const torch::Tensor& starts_now, int shards,
                             ThreadPool& pool) {
  const auto forward_part = [&](int64_t lo, int64_t hi) {
    torch::NoGradGuard ng;  // grad mode is per thread
    const std::vector<const Observation*> mine(obs.begin() + lo, obs.begin() + hi);
    PolicyInput in = model->make_input(mine);
    if (memory.defined()) in.memory = memory.slice(0, lo, hi);  // without memory it is ignored, as are the starts
    return model->forward_sequence(in, 1, starts_now.slice(0, lo, hi).unsqueeze(0));
  };
  const auto n = static_cast<int64_t>(obs.size());
  if (shards == 1) return forward_part(0, n);
  std::vector<PolicyOutput> parts(static_cast<size_t>(shards));
  for_each_part(pool, shards, [&](int s) {
    const auto [lo, hi] = part_bounds(n, shards, s);
    parts[static_cast<size_t>(s)] = forward_part(lo, hi);
  });
  return concat(parts);
}

void set_lr(torch::optim::Adam& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

// A resumed run must be the same run: every key but the thread count agrees.
bool same_run_config(const TrainConfig& a, const TrainConfig& b) {
  nlohmann::json ja = config_to_json(a), jb = config_to_json(b);
  ja.erase("threads");
  jb.erase("threads");
  return ja == jb;
}

nlohmann::json env_state_to_json(const BatchedEnvState& st) {
  return {{"rng", st.rng}, {"episode_seed", st.episode_seed}, {"episode_actions", st.episode_actions}};
}

BatchedEnvState env_state_from_json(const nlohmann::json& j) {
  BatchedEnvState st;
  st.rng = j.at("rng").get<std::vector<std::array<uint64_t, 4>>>();
  st.episode_seed = j.at("episode_seed").get<std::vector<uint64_t>>();
  // Older checkpoints restart their episodes in flight.
  if (j.contains("episode_actions")) st.episode_actions = j.at("episode_actions").get<std::vector<std::vector<int>>>();
  return st;
}

// A float tensor's values as their bit patterns: JSON keeps them exactly.
nlohmann::json tensor_bits(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  std::vector<uint32_t> bits(static_cast<size_t>(c.numel()));
  std::memcpy(bits.data(), c.data_ptr<float>(), bits.size() * sizeof(float));
  return {{"shape", c.sizes().vec()}, {"bits", bits}};
}

torch::Tensor tensor_from_bits(const nlohmann::json& j) {
  const auto bits = j.at("bits").get<std::vector<uint32_t>>();
  torch::Tensor t = torch::empty(j.at("shape").get<std::vector<int64_t>>());
  if (static_cast<size_t>(t.numel()) != bits.size()) throw std::runtime_error("recurrent state of the wrong size");
  std::memcpy(t.data_ptr<float>(), bits.data(), bits.size() * sizeof(float));
  return t;
}

// metrics.csv cut back to the rows of updates 1..last (a stopped run may have
// logged a row or two past its last checkpoint).
std::string metrics_rows_upto(const fs::path& path, const std::string& header, int64_t last) {
  std::ifstream in(path);
  std::string out = header, line;
  std::getline(in, line);  // the old header
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    if (comma == std::string::npos) break;
    int64_t update = 0;
    try {
      update = std::stoll(line.substr(0, comma));
    } catch (const std::exception&) {
      break;
    }
    if (update > last) break;
    out += line + "\n";
  }
  return out;
}

}  // namespace

void check_update_finite(const torch::Tensor& loss, PolicyModel& model, int64_t update, const fs::path& ck_path) {
  if (!std::isfinite(loss.item<double>()) || !non_finite_weight(model).empty())
    throw std::runtime_error("training diverged at update " + std::to_string(update) +
                             " (a loss or weight became NaN or infinite; lower lr): " +
                             (fs::exists(ck_path) ? ck_path.string() + " holds the last good state"
                                                  : std::string("no checkpoint was written yet")));
}

TrainResult train(const TrainConfig& cfg, const TrainOptions& opts) {
  cfg.validate();
  opts.dist.validate();
  std::unique_ptr<ProcessGroup> pg;
  if (opts.dist.enabled()) pg = std::make_unique<ProcessGroup>(opts.dist);
  const int W = opts.dist.world_size, R = opts.dist.rank;
  const bool lead = R == 0;  // the worker that writes out_dir
  // Workers on one machine share its cores.
  const int threads = pg && cfg.threads == 0 ? std::max(1, num_cores() / opts.dist.local_world_size) : cfg.threads;
  // Shards run on the threads, one LibTorch thread each.
  set_torch_threads(cfg.shards > 1 ? 1 : threads);
  ThreadPool shard_pool(cfg.shards > 1 ? std::min(cfg.shards, threads > 0 ? threads : num_cores()) : 1);
  PolicyModel model{nullptr};
  {
    // The global generator: workers sharing a process initialise in turn.
    static std::mutex init_mutex;
    std::lock_guard<std::mutex> lock(init_mutex);
    torch::manual_seed(cfg.seed);
    // Built before the folder exists: a model over the size budget is refused there.
    if (!opts.resume) model = build_model(cfg);
  }
  if (lead) ensure_writable_dir(opts.out_dir);
  const fs::path ck_path = opts.out_dir / "checkpoint.pt";
  const fs::path metrics_path = opts.out_dir / "metrics.csv";

  // Every worker holds the same generator and draws the same shapes from it,
  // so its state in checkpoint.pt serves them all.
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(derive_seed(cfg.seed, 7));
  const int N = cfg.num_envs, T = cfg.num_steps;
  // Alone, the envs step on every core; a worker keeps to its share.
  const int env_threads = std::min(N, pg ? threads : num_cores());
  BatchedEnv envs(N, [&](int) { return cfg.task.make_env(); }, derive_seed(cfg.seed, 1), env_threads);
  if (R > 0) {
    std::vector<uint64_t> rng_seeds(static_cast<size_t>(N));
    for (int i = 0; i < N; ++i)
      rng_seeds[static_cast<size_t>(i)] = derive_seed(derive_seed(cfg.seed, 1), static_cast<uint64_t>(R) * N + i);
    envs.reseed(rng_seeds);
  }
  envs.reset();

  TrainCounters counters;
  std::deque<bool> window;
  std::deque<float> window_spl;  // the same episodes' SPL
  int window_hits = 0;
  nlohmann::json saved_memory;  // a resumed run's recurrent state
  if (opts.resume) {
    LoadedCheckpoint ck = load_checkpoint(ck_path);
    if (!same_run_config(ck.meta.config, cfg))
      throw std::invalid_argument("cannot resume " + opts.out_dir.string() +
                                  ": its checkpoint.pt was trained with another config");
    const int saved_world = ck.meta.extra.value("world_size", 1);
    if (saved_world != W)
      throw std::invalid_argument("cannot resume " + opts.out_dir.string() + ": its checkpoint.pt was written by " +
                                  std::to_string(saved_world) + " worker(s), this run has " + std::to_string(W));
    // One worker's state: its envs, SR window and recurrent state.
    const bool per_worker = W > 1 && ck.meta.extra.contains("workers") && ck.meta.extra.at("workers").is_array() &&
                            static_cast<int>(ck.meta.extra.at("workers").size()) == W;
    if (W > 1 && !per_worker)
      throw std::runtime_error("cannot resume " + opts.out_dir.string() + ": checkpoint.pt holds no state per worker");
    const nlohmann::json& mine = per_worker ? ck.meta.extra.at("workers").at(static_cast<size_t>(R)) : ck.meta.extra;
    if (!ck.generator_state.defined() || !mine.contains("envs") || !mine.contains("window"))
      throw std::runtime_error("cannot resume " + opts.out_dir.string() + ": checkpoint.pt holds no resume state");
    model = ck.model;
    gen.set_state(ck.generator_state);
    envs.restore(env_state_from_json(mine.at("envs")));
    for (char c : mine.at("window").get<std::string>()) {
      window.push_back(c == '1');
      window_hits += c == '1';
    }
    // Checkpoints written before the spl column have no SPL window: it refills.
    if (mine.contains("window_spl"))
      for (float v : mine.at("window_spl").get<std::vector<float>>()) window_spl.push_back(v);
    counters = ck.meta.counters;
    if (mine.contains("memory")) saved_memory = mine.at("memory");
  }
  // With memory: each env's recurrent state, and which envs stand at an
  // episode's first observation (their state is zeroed before the step).
  torch::Tensor memory = model->initial_memory(N);
  auto starts_now = torch::ones({N});
  if (model->has_memory() && opts.resume) {
    if (saved_memory.is_null())
      throw std::runtime_error("cannot resume " + opts.out_dir.string() + ": checkpoint.pt holds no recurrent state");
    memory = tensor_from_bits(saved_memory);
    if (memory.sizes() != model->initial_memory(N).sizes())
      throw std::runtime_error("cannot resume " + opts.out_dir.string() + ": recurrent state of the wrong size");
    for (int i = 0; i < N; ++i) starts_now[i] = envs.episode_step(i) == 0 ? 1.f : 0.f;
  }
  if (pg) broadcast_weights(*pg, model);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr).eps(1e-5));
  if (opts.resume) load_optimizer_state(ck_path, &opt);
  if (lead) write_file_atomic(opts.out_dir / "config.json", config_to_json(cfg).dump(2) + "\n");

  const int64_t B = cfg.batch_size();  // per worker
  const int64_t num_updates = (cfg.steps + B * W - 1) / (B * W);
  const int64_t mb_size = B / cfg.num_minibatches;

  // comm_s: the part of the update spent in all-reduces (with several workers).
  const char* header =
      "update,env_steps,episodes,success_rate,spl,policy_loss,value_loss,entropy,approx_kl,clipfrac,lr,"
      "env_s,infer_s,learn_s,comm_s,steps_per_s,wall_s\n";
  std::ofstream metrics;
  if (lead) {
    if (opts.resume)  // the rows up to the checkpoint; later ones are redone
      write_file_atomic(metrics_path, metrics_rows_upto(metrics_path, header, counters.updates));
    else
      write_file_atomic(metrics_path, std::string(header));
    metrics.open(metrics_path, std::ios::app);
    if (!metrics) throw std::runtime_error("cannot write " + metrics_path.string());
  }

  std::vector<Observation> store(static_cast<size_t>(B));
  auto actions = torch::zeros({T, N}, torch::kInt64);
  auto logprobs = torch::zeros({T, N});
  auto values = torch::zeros({T, N});
  auto rewards = torch::zeros({T, N});
  auto dones = torch::zeros({T, N});
  auto starts = torch::zeros({T, N});  // with memory: step t begins an episode
  torch::Tensor memory0;               // with memory: the states before step 0
  std::vector<int> step_actions(static_cast<size_t>(N));

  const auto t0 = Clock::now();
  const double wall_before = counters.wall_seconds;
  auto last_print = t0;
  const bool progress = opts.progress && lead;
  const bool tty = progress && ::isatty(STDERR_FILENO);
  auto next_mark = [&](int64_t every) { return every > 0 ? (counters.env_steps / every + 1) * every : 0; };
  int64_t next_snapshot = next_mark(cfg.snapshot_every);
  int64_t next_checkpoint = next_mark(cfg.checkpoint_every);
  if (lead && cfg.snapshot_every > 0) fs::create_directories(opts.out_dir / "snapshots");
  auto meta = [&] {
    CheckpointMeta m;
    m.config = cfg;
    m.counters = counters;
    return m;
  };
  int64_t gathers = 0;  // names each gather's store keys
  auto save_resume_point = [&] {
    nlohmann::json mine;
    mine["envs"] = env_state_to_json(envs.state());
    std::string w;
    for (bool b : window) w += b ? '1' : '0';
    mine["window"] = w;
    mine["window_spl"] = std::vector<float>(window_spl.begin(), window_spl.end());
    if (memory.defined()) mine["memory"] = tensor_bits(memory);
    std::vector<std::string> all;
    if (pg) all = pg->gather(mine.dump(), "worker_state/" + std::to_string(++gathers));
    if (!lead) return;
    CheckpointMeta m = meta();
    for (const auto& kv : mine.items()) m.extra[kv.key()] = kv.value();  // rank 0's, where a single run keeps it
    if (pg) {
      m.extra["world_size"] = W;
      m.extra["workers"] = nlohmann::json::array();
      for (const std::string& state : all) m.extra["workers"].push_back(nlohmann::json::parse(state));
    }
    save_checkpoint(ck_path, model, &opt, gen.get_state(), m);
  };
  TrainResult result;
  result.window_success_rate = window.empty() ? 0.0 : static_cast<double>(window_hits) / window.size();

  for (int64_t update = counters.updates + 1; update <= num_updates; ++update) {
    const double lr = cfg.anneal_lr ? cfg.lr * (1.0 - static_cast<double>(update - 1) / num_updates) : cfg.lr;
    set_lr(opt, lr);

    model->eval();
    // Where this update's wall time went: stepping the envs, the rollout's
    // forward passes (with sampling and bookkeeping), the PPO epochs.
    const auto t_rollout = Clock::now();
    double env_s = 0;
    int64_t new_episodes = 0;
    const double comm_before = pg ? pg->collective_seconds() : 0.0;
    if (memory.defined()) memory0 = memory.clone();
    for (int t = 0; t < T; ++t) {
      const auto obs = envs.observations();
      for (int i = 0; i < N; ++i) store[static_cast<size_t>(t * N + i)] = *obs[static_cast<size_t>(i)];
      {
        torch::NoGradGuard ng;
        starts[t] = starts_now;
        const PolicyOutput out = rollout_forward(model, obs, memory, starts_now, cfg.shards, shard_pool);
        memory = out.memory;
        const Dist d{torch::log_softmax(out.logits, -1)};
        // One uniform draw per global env, inverted through the env's CDF: the
        // actions do not depend on how the envs are split across workers.
        const auto u = torch::rand({static_cast<int64_t>(N) * W}, gen).slice(0, int64_t{R} * N, int64_t{R + 1} * N);
        const auto a = (d.logp.exp().cumsum(1) < u.unsqueeze(1)).sum(1).clamp_max(d.logp.size(1) - 1);
        actions[t] = a;
        logprobs[t] = d.log_prob(a);
        values[t] = out.value;
        const int64_t* ap = a.data_ptr<int64_t>();
        for (int i = 0; i < N; ++i) step_actions[static_cast<size_t>(i)] = static_cast<int>(ap[i]);
      }
      const auto t_env = Clock::now();
      const auto& res = envs.step(step_actions);
      env_s += seconds_since(t_env);
      auto r = rewards.accessor<float, 2>();
      auto dn = dones.accessor<float, 2>();
      for (int i = 0; i < N; ++i) {
        const StepOutput& o = res[static_cast<size_t>(i)];
        r[t][i] = o.reward;
        dn[t][i] = o.done ? 1.f : 0.f;
        starts_now[i] = dn[t][i];
        if (o.done) {
          ++new_episodes;
          window.push_back(o.info.success);
          window_hits += o.info.success;
          window_spl.push_back(static_cast<float>(o.info.spl));
          if (static_cast<int>(window.size()) > cfg.sr_window) {
            window_hits -= window.front();
            window.pop_front();
          }
          if (static_cast<int>(window_spl.size()) > cfg.sr_window) window_spl.pop_front();
        }
      }
      counters.env_steps += static_cast<int64_t>(N) * W;
    }

    torch::Tensor next_value;
    if (dones[T - 1].min().item<float>() == 1.f) {
      next_value = torch::zeros({N});  // every episode just ended: nothing to bootstrap
    } else {
      torch::NoGradGuard ng;
      next_value = rollout_forward(model, envs.observations(), memory, starts_now, cfg.shards, shard_pool).value;
    }
    const auto adv = compute_gae(rewards, values, dones, next_value, cfg.ppo.gamma, cfg.ppo.gae_lambda);
    const auto b_adv = adv.reshape({-1});
    const auto b_returns = (adv + values).reshape({-1});
    const auto b_values = values.reshape({-1});
    const auto b_logprobs = logprobs.reshape({-1});
    const auto b_actions = actions.reshape({-1});

    const auto t_learn = Clock::now();
    const double infer_s = std::chrono::duration<double>(t_learn - t_rollout).count() - env_s;
    model->train();
    PpoLoss last;
    const int64_t mb_envs = N / cfg.num_minibatches;
    const std::vector<torch::Tensor> params = model->parameters();
    // With memory a minibatch is whole env sequences (ppo_atari_lstm.py): the
    // rows t * N + e of its envs e, t-major.
    const auto rows_of_envs = [&](const torch::Tensor& env_ids) {
      return (torch::arange(T, torch::kInt64).unsqueeze(1) * N + env_ids.unsqueeze(0)).reshape({-1});
    };
    // ids: envs with memory, rows without; idx: their rows.
    const auto rows_of = [&](const torch::Tensor& ids) { return memory.defined() ? rows_of_envs(ids) : ids; };
    const auto forward_minibatch = [&](const torch::Tensor& ids, const torch::Tensor& idx) {
      std::vector<const Observation*> mb_obs;
      const int64_t* ip = idx.data_ptr<int64_t>();
      for (int64_t k = 0; k < idx.numel(); ++k) mb_obs.push_back(&store[static_cast<size_t>(ip[k])]);
      PolicyInput in = model->make_input(mb_obs);
      if (!memory.defined()) return model->forward(in);
      in.memory = memory0.index_select(0, ids);
      return model->forward_sequence(in, T, starts.index_select(1, ids));
    };
    for (int epoch = 0; epoch < cfg.update_epochs; ++epoch) {
      const auto perm = torch::randperm(memory.defined() ? N : B, gen, torch::kInt64);
      const int64_t step = memory.defined() ? mb_envs : mb_size, total = memory.defined() ? N : B;
      for (int64_t start = 0; start + step <= total; start += step) {
        const torch::Tensor ids = perm.slice(0, start, start + step);
        torch::Tensor idx;
        PolicyOutput out;
        std::vector<PolicyOutput> parts(static_cast<size_t>(cfg.shards));
        if (cfg.shards == 1) {
          idx = rows_of(ids);
          out = forward_minibatch(ids, idx);
        } else {
          std::vector<torch::Tensor> part_idx(parts.size());
          for_each_part(shard_pool, cfg.shards, [&](int s) {
            torch::AutoGradMode grad_on(true);
            const auto [lo, hi] = part_bounds(ids.size(0), cfg.shards, s);
            const torch::Tensor mine = ids.slice(0, lo, hi);
            part_idx[static_cast<size_t>(s)] = rows_of(mine);
            parts[static_cast<size_t>(s)] = forward_minibatch(mine, part_idx[static_cast<size_t>(s)]);
          });
          idx = torch::cat(part_idx);
          // The loss sees the whole minibatch, as unsharded (advantages are
          // normalised over it); its gradient then enters each part's graph
          // at that part's outputs.
          const PolicyOutput joined = concat(parts);
          out.logits = joined.logits.detach().requires_grad_(true);
          out.value = joined.value.detach().requires_grad_(true);
        }
        const Dist d{torch::log_softmax(out.logits, -1)};
        last = ppo_loss(d.log_prob(b_actions.index_select(0, idx)), b_logprobs.index_select(0, idx),
                        b_adv.index_select(0, idx), out.value, b_values.index_select(0, idx),
                        b_returns.index_select(0, idx), d.entropy(), cfg.ppo);
        opt.zero_grad();
        last.loss.backward();
        if (cfg.shards > 1) {
          std::vector<std::vector<torch::Tensor>> grads(parts.size());
          std::vector<int64_t> offset(parts.size() + 1, 0);
          for (size_t s = 0; s < parts.size(); ++s) offset[s + 1] = offset[s] + parts[s].value.size(0);
          for_each_part(shard_pool, cfg.shards, [&](int si) {
            const auto s = static_cast<size_t>(si);
            grads[s] = torch::autograd::grad({parts[s].logits, parts[s].value}, params,
                                             {out.logits.grad().slice(0, offset[s], offset[s + 1]),
                                              out.value.grad().slice(0, offset[s], offset[s + 1])},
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
        if (pg) average_gradients(*pg, model);
        torch::nn::utils::clip_grad_norm_(model->parameters(), cfg.ppo.max_grad_norm);
        opt.step();
      }
    }
    check_update_finite(last.loss, model, update, ck_path);
    counters.updates = update;
    const bool last_update = update == num_updates;
    // This update's episodes and the SR windows, pooled over workers, and
    // whether any worker was asked to stop.
    double spl_sum = 0;
    for (float v : window_spl) spl_sum += v;
    double pooled[6] = {static_cast<double>(new_episodes), static_cast<double>(window_hits),
                        static_cast<double>(window.size()), spl_sum, static_cast<double>(window_spl.size()),
                        !last_update && opts.should_stop && opts.should_stop() ? 1.0 : 0.0};
    if (pg) {
      torch::Tensor t = torch::from_blob(pooled, {6}, torch::kDouble);
      pg->allreduce_sum(t, "the update's statistics");
    }
    counters.episodes += static_cast<int64_t>(pooled[0]);
    const bool stop = pooled[5] > 0;
    const double learn_s = seconds_since(t_learn);
    const double comm_s = pg ? pg->collective_seconds() - comm_before : 0.0;

    const double wall = wall_before + std::chrono::duration<double>(Clock::now() - t0).count();
    counters.wall_seconds = wall;
    const double sr = pooled[2] > 0 ? pooled[1] / pooled[2] : 0.0;
    const double spl = pooled[4] > 0 ? pooled[3] / pooled[4] : 0.0;
    const double sps = counters.env_steps / std::max(wall, 1e-9);  // over the whole run, resumes included
    if (lead) {
      metrics << update << ',' << counters.env_steps << ',' << counters.episodes << ',' << sr << ',' << spl << ','
              << last.pg_loss.item<double>() << ',' << last.v_loss.item<double>() << ','
              << last.entropy.item<double>() << ',' << last.approx_kl.item<double>() << ','
              << last.clipfrac.item<double>() << ',' << lr << ',' << env_s << ',' << infer_s << ',' << learn_s << ','
              << comm_s << ',' << sps << ',' << wall << '\n';
      metrics.flush();
      if (!metrics) throw std::runtime_error("cannot write " + metrics_path.string());
    }

    if (cfg.snapshot_every > 0 && counters.env_steps >= next_snapshot) {
      if (lead)
        save_checkpoint(opts.out_dir / "snapshots" / ("step_" + std::to_string(counters.env_steps) + ".pt"), model,
                      nullptr, torch::Tensor(), meta());
      next_snapshot = next_mark(cfg.snapshot_every);
    }
    if (cfg.checkpoint_every > 0 && counters.env_steps >= next_checkpoint) {
      save_resume_point();
      next_checkpoint = next_mark(cfg.checkpoint_every);
    }

    const auto now = Clock::now();
    if (progress && (last_update || std::chrono::duration<double>(now - last_print).count() >= (tty ? 1.0 : 15.0))) {
      last_print = now;
      const double eta = (std::min(cfg.steps, num_updates * B * W) - counters.env_steps) / std::max(sps, 1e-9);
      const std::string workers = W > 1 ? " x" + std::to_string(W) + " workers" : "";
      std::fprintf(stderr, "%s[train %s%s] %s/%s steps  SR %.3f  %s steps/s  elapsed %s  ETA %s%s",
                   tty ? "\r" : "", cfg.model.c_str(), workers.c_str(), human(counters.env_steps).c_str(),
                   human(static_cast<double>(num_updates * B * W)).c_str(), sr, human(sps).c_str(),
                   duration(wall).c_str(), duration(eta).c_str(), tty && !last_update ? "   " : "\n");
    }
    result.window_success_rate = sr;
    if (stop) {
      if (tty) std::fputc('\n', stderr);
      result.stopped = true;
      break;
    }
  }

  save_resume_point();
  result.counters = counters;
  result.workers = W;
  result.weights_digest = weights_digest(model);
  if (pg) {
    // Equal on every worker iff each byte has zero variance over the workers
    // ((sum x)^2 == W sum x^2); the sums stay exact in doubles.
    double pieces[16];
    for (int k = 0; k < 8; ++k) {
      const double x = static_cast<double>((result.weights_digest >> (8 * k)) & 0xff);
      pieces[k] = x;
      pieces[8 + k] = x * x;
    }
    torch::Tensor t = torch::from_blob(pieces, {16}, torch::kDouble);
    pg->allreduce_sum(t, "the weight digests");
    for (int k = 0; k < 8; ++k)
      if (pieces[k] * pieces[k] != W * pieces[8 + k])
        throw std::runtime_error("distributed training, worker " + std::to_string(R) + " of " + std::to_string(W) +
                                 ": the workers' weights differ at the end of training");
  }
  return result;
}

EvalResult evaluate(PolicyModel& model, const TrainConfig& train_cfg, int64_t episodes, uint64_t seed,
                    bool sample) {
  if (episodes < 1) throw std::invalid_argument("evaluation needs at least one episode");
  train_cfg.validate();
  TaskConfig task = train_cfg.task;
  task.nav3d.curriculum_start_prob = 0;  // a training aid: evaluation starts where the task starts
  torch::NoGradGuard ng;
  model->eval();
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(derive_seed(seed, 11));
  // A 3D env holds a physics world and a navigation grid: fewer at once.
  const int n = static_cast<int>(std::min<int64_t>(task.kind == TaskKind::k3D ? 16 : 64, episodes));
  BatchedEnv envs(n, [&task](int) { return task.make_env(); }, 0, std::min(n, num_cores()), kManualReset);
  EvalTally tally;
  std::vector<const Observation*> batch;
  torch::Tensor memory = model->initial_memory(n);  // with memory: each env's state
  EpisodeHooks hooks;
  hooks.on_start = [&](int i, int64_t) {
    if (memory.defined()) memory[i].zero_();
  };
  hooks.act = [&](const std::vector<int>& live, std::vector<int>* acts) {
    batch.clear();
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
    acts->assign(ap, ap + live.size());
  };
  hooks.on_step = [&](int i, int64_t, int, const StepOutput& o) {
    if (!o.done) return;
    tally.add(o);
    if (task.kind == TaskKind::k3D) tally.add_outcome(episode_outcome(static_cast<const Env3D&>(envs.env(i)), o));
  };
  play_episodes(envs, episodes, [seed](int64_t k) { return eval_episode_seed(seed, k); }, hooks);
  return tally.result();
}

}  // namespace relnav
