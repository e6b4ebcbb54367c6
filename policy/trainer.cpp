#include "policy/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "sim/env/batched_env.h"
#include "sim/env/episode_loop.h"
#include "sim/task2d/env_2d.h"
#include "sim/io/file_io.h"
#include "sim/env/thread_pool.h"
#include "policy/torch_runtime.h"

namespace relnav {

namespace fs = std::filesystem;

uint64_t eval_episode_seed(uint64_t seed, int64_t k) {
  if (seed >= (1ull << 31)) throw std::invalid_argument("evaluation seed must be below 2^31");
  if (k < 0 || k >= (1ll << 32)) throw std::invalid_argument("evaluation episode index out of range");
  return kEvalSeedBase + (seed << 32) + static_cast<uint64_t>(k);
}

namespace {

using Clock = std::chrono::steady_clock;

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
  return {{"rng", st.rng}, {"episode_seed", st.episode_seed}};
}

BatchedEnvState env_state_from_json(const nlohmann::json& j) {
  BatchedEnvState st;
  st.rng = j.at("rng").get<std::vector<std::array<uint64_t, 4>>>();
  st.episode_seed = j.at("episode_seed").get<std::vector<uint64_t>>();
  return st;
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

TrainResult train(const TrainConfig& cfg, const TrainOptions& opts) {
  cfg.validate();
  set_torch_threads(cfg.threads);
  ensure_writable_dir(opts.out_dir);
  const fs::path ck_path = opts.out_dir / "checkpoint.pt";
  const fs::path metrics_path = opts.out_dir / "metrics.csv";

  torch::manual_seed(cfg.seed);
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(derive_seed(cfg.seed, 7));
  const int N = cfg.num_envs, T = cfg.num_steps;
  const int env_threads = std::min(N, num_cores());
  BatchedEnv envs(N, [&](int) { return cfg.task.make_env(); }, derive_seed(cfg.seed, 1), env_threads);
  envs.reset();

  TrainCounters counters;
  std::deque<bool> window;
  int window_hits = 0;
  PolicyModel model{nullptr};
  CheckpointMeta resumed;
  if (opts.resume) {
    LoadedCheckpoint ck = load_checkpoint(ck_path);
    if (!same_run_config(ck.meta.config, cfg))
      throw std::invalid_argument("cannot resume " + opts.out_dir.string() +
                                  ": its checkpoint.pt was trained with another config");
    if (!ck.generator_state.defined() || !ck.meta.extra.contains("envs") || !ck.meta.extra.contains("window"))
      throw std::runtime_error("cannot resume " + opts.out_dir.string() + ": checkpoint.pt holds no resume state");
    model = ck.model;
    gen.set_state(ck.generator_state);
    envs.restore(env_state_from_json(ck.meta.extra.at("envs")));
    for (char c : ck.meta.extra.at("window").get<std::string>()) {
      window.push_back(c == '1');
      window_hits += c == '1';
    }
    counters = ck.meta.counters;
  } else {
    model = build_model(cfg);
  }
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr).eps(1e-5));
  if (opts.resume) load_optimizer_state(ck_path, &opt);
  write_file_atomic(opts.out_dir / "config.json", config_to_json(cfg).dump(2) + "\n");

  const int64_t B = cfg.batch_size();
  const int64_t num_updates = (cfg.steps + B - 1) / B;
  const int64_t mb_size = B / cfg.num_minibatches;

  const char* header =
      "update,env_steps,episodes,success_rate,policy_loss,value_loss,entropy,approx_kl,clipfrac,lr,"
      "steps_per_s,wall_s\n";
  if (opts.resume)  // the rows up to the checkpoint; later ones are redone
    write_file_atomic(metrics_path, metrics_rows_upto(metrics_path, header, counters.updates));
  else
    write_file_atomic(metrics_path, std::string(header));
  std::ofstream metrics(metrics_path, std::ios::app);
  if (!metrics) throw std::runtime_error("cannot write " + metrics_path.string());

  std::vector<Observation> store(static_cast<size_t>(B));
  auto actions = torch::zeros({T, N}, torch::kInt64);
  auto logprobs = torch::zeros({T, N});
  auto values = torch::zeros({T, N});
  auto rewards = torch::zeros({T, N});
  auto dones = torch::zeros({T, N});
  std::vector<int> step_actions(static_cast<size_t>(N));

  const auto t0 = Clock::now();
  const double wall_before = counters.wall_seconds;
  auto last_print = t0;
  const bool tty = opts.progress && ::isatty(STDERR_FILENO);
  auto next_mark = [&](int64_t every) { return every > 0 ? (counters.env_steps / every + 1) * every : 0; };
  int64_t next_snapshot = next_mark(cfg.snapshot_every);
  int64_t next_checkpoint = next_mark(cfg.checkpoint_every);
  if (cfg.snapshot_every > 0) fs::create_directories(opts.out_dir / "snapshots");
  auto meta = [&] {
    CheckpointMeta m;
    m.config = cfg;
    m.counters = counters;
    return m;
  };
  auto save_resume_point = [&] {
    CheckpointMeta m = meta();
    m.extra["envs"] = env_state_to_json(envs.state());
    std::string w;
    for (bool b : window) w += b ? '1' : '0';
    m.extra["window"] = w;
    save_checkpoint(ck_path, model, &opt, gen.get_state(), m);
  };
  TrainResult result;

  for (int64_t update = counters.updates + 1; update <= num_updates; ++update) {
    const double lr = cfg.anneal_lr ? cfg.lr * (1.0 - static_cast<double>(update - 1) / num_updates) : cfg.lr;
    set_lr(opt, lr);

    model->eval();
    for (int t = 0; t < T; ++t) {
      const auto obs = envs.observations();
      for (int i = 0; i < N; ++i) store[static_cast<size_t>(t * N + i)] = *obs[static_cast<size_t>(i)];
      {
        torch::NoGradGuard ng;
        const PolicyOutput out = model->forward(model->make_input(obs));
        const Dist d{torch::log_softmax(out.logits, -1)};
        const auto a = torch::multinomial(d.logp.exp(), 1, true, gen).squeeze(1);
        actions[t] = a;
        logprobs[t] = d.log_prob(a);
        values[t] = out.value;
        const int64_t* ap = a.data_ptr<int64_t>();
        for (int i = 0; i < N; ++i) step_actions[static_cast<size_t>(i)] = static_cast<int>(ap[i]);
      }
      const auto& res = envs.step(step_actions);
      auto r = rewards.accessor<float, 2>();
      auto dn = dones.accessor<float, 2>();
      for (int i = 0; i < N; ++i) {
        const StepOutput& o = res[static_cast<size_t>(i)];
        r[t][i] = o.reward;
        dn[t][i] = o.done ? 1.f : 0.f;
        if (o.done) {
          ++counters.episodes;
          window.push_back(o.info.success);
          window_hits += o.info.success;
          if (static_cast<int>(window.size()) > cfg.sr_window) {
            window_hits -= window.front();
            window.pop_front();
          }
        }
      }
      counters.env_steps += N;
    }

    torch::Tensor next_value;
    if (dones[T - 1].min().item<float>() == 1.f) {
      next_value = torch::zeros({N});  // every episode just ended: nothing to bootstrap
    } else {
      torch::NoGradGuard ng;
      next_value = model->forward(model->make_input(envs.observations())).value;
    }
    const auto adv = compute_gae(rewards, values, dones, next_value, cfg.ppo.gamma, cfg.ppo.gae_lambda);
    const auto b_adv = adv.reshape({-1});
    const auto b_returns = (adv + values).reshape({-1});
    const auto b_values = values.reshape({-1});
    const auto b_logprobs = logprobs.reshape({-1});
    const auto b_actions = actions.reshape({-1});

    model->train();
    PpoLoss last;
    std::vector<const Observation*> mb_obs;
    for (int epoch = 0; epoch < cfg.update_epochs; ++epoch) {
      const auto perm = torch::randperm(B, gen, torch::kInt64);
      for (int64_t start = 0; start + mb_size <= B; start += mb_size) {
        const auto idx = perm.slice(0, start, start + mb_size);
        mb_obs.clear();
        const int64_t* ip = idx.data_ptr<int64_t>();
        for (int64_t k = 0; k < mb_size; ++k) mb_obs.push_back(&store[static_cast<size_t>(ip[k])]);
        const PolicyOutput out = model->forward(model->make_input(mb_obs));
        const Dist d{torch::log_softmax(out.logits, -1)};
        last = ppo_loss(d.log_prob(b_actions.index_select(0, idx)), b_logprobs.index_select(0, idx),
                        b_adv.index_select(0, idx), out.value, b_values.index_select(0, idx),
                        b_returns.index_select(0, idx), d.entropy(), cfg.ppo);
        opt.zero_grad();
        last.loss.backward();
        torch::nn::utils::clip_grad_norm_(model->parameters(), cfg.ppo.max_grad_norm);
        opt.step();
      }
    }
    counters.updates = update;

    const double wall = wall_before + std::chrono::duration<double>(Clock::now() - t0).count();
    counters.wall_seconds = wall;
    const double sr = window.empty() ? 0.0 : static_cast<double>(window_hits) / window.size();
    const double sps = counters.env_steps / std::max(wall, 1e-9);  // over the whole run, resumes included
    metrics << update << ',' << counters.env_steps << ',' << counters.episodes << ',' << sr << ','
            << last.pg_loss.item<double>() << ',' << last.v_loss.item<double>() << ','
            << last.entropy.item<double>() << ',' << last.approx_kl.item<double>() << ','
            << last.clipfrac.item<double>() << ',' << lr << ',' << sps << ',' << wall << '\n';
    metrics.flush();
    if (!metrics) throw std::runtime_error("cannot write " + metrics_path.string());

    if (cfg.snapshot_every > 0 && counters.env_steps >= next_snapshot) {
      save_checkpoint(opts.out_dir / "snapshots" / ("step_" + std::to_string(counters.env_steps) + ".pt"), model,
                      nullptr, torch::Tensor(), meta());
      next_snapshot = next_mark(cfg.snapshot_every);
    }
    if (cfg.checkpoint_every > 0 && counters.env_steps >= next_checkpoint) {
      save_resume_point();
      next_checkpoint = next_mark(cfg.checkpoint_every);
    }

    const auto now = Clock::now();
    const bool last_update = update == num_updates;
    if (opts.progress && (last_update || std::chrono::duration<double>(now - last_print).count() >= (tty ? 1.0 : 15.0))) {
      last_print = now;
      const double eta = (std::min(cfg.steps, num_updates * B) - counters.env_steps) / std::max(sps, 1e-9);
      std::fprintf(stderr, "%s[train %s] %s/%s steps  SR %.3f  %s steps/s  elapsed %s  ETA %s%s",
                   tty ? "\r" : "", cfg.model.c_str(), human(counters.env_steps).c_str(),
                   human(static_cast<double>(num_updates * B)).c_str(), sr, human(sps).c_str(),
                   duration(wall).c_str(), duration(eta).c_str(), tty && !last_update ? "   " : "\n");
    }
    if (!last_update && opts.should_stop && opts.should_stop()) {
      if (opts.progress && tty) std::fputc('\n', stderr);
      result.stopped = true;
      break;
    }
  }

  save_resume_point();
  result.counters = counters;
  result.window_success_rate = window.empty() ? 0.0 : static_cast<double>(window_hits) / window.size();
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
  int64_t wins = 0, steps = 0;
  double spl = 0;
  std::vector<const Observation*> batch;
  EpisodeHooks hooks;
  hooks.act = [&](const std::vector<int>& live, std::vector<int>* acts) {
    batch.clear();
    for (int j : live) batch.push_back(&envs.observation(j));
    const PolicyOutput out = model->forward(model->make_input(batch));
    const auto a = sample ? torch::multinomial(torch::softmax(out.logits, -1), 1, true, gen).squeeze(1)
                          : out.logits.argmax(-1);
    const int64_t* ap = a.data_ptr<int64_t>();
    acts->assign(ap, ap + live.size());
  };
  hooks.on_step = [&](int, int64_t, int, const StepOutput& o) {
    if (!o.done) return;
    wins += o.info.success;
    spl += o.info.spl;
    steps += o.info.episode_steps;
  };
  play_episodes(envs, episodes, [seed](int64_t k) { return eval_episode_seed(seed, k); }, hooks);
  EvalResult r;
  r.episodes = episodes;
  r.success_rate = static_cast<double>(wins) / static_cast<double>(episodes);
  r.std_error = std::sqrt(r.success_rate * (1 - r.success_rate) / static_cast<double>(episodes));
  r.spl = spl / static_cast<double>(episodes);
  r.episode_length = static_cast<double>(steps) / static_cast<double>(episodes);
  return r;
}

}  // namespace relnav
