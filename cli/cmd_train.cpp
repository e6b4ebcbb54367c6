// relnav train / relnav eval: PPO training runs and held-out evaluation.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "policy/checkpoint.h"
#include "policy/trainer.h"
#include "sim/file_io.h"

namespace relnav::cli {

namespace {

struct TrainArgs {
  std::string config_file, out;
  std::vector<std::string> overrides;
  // Flags that mirror config keys; applied only when given.
  std::string task, model, distractors, dummy_types;
  long long steps = 0, seed = 0;
  int threads = 0;
  CLI::Option *o_task, *o_model, *o_distractors, *o_dummy, *o_steps, *o_seed, *o_threads;
};

void run_train(const TrainArgs& a) {
  TrainConfig cfg;
  if (!a.config_file.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(a.config_file));
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("config " + a.config_file + ": not valid JSON (" + e.what() + ")");
    }
    try {
      apply_json(&cfg, j);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config " + a.config_file + ": " + e.what());
    }
  }
  if (a.o_task->count()) set_config_value(&cfg, "task", a.task);
  if (a.o_model->count()) set_config_value(&cfg, "model", a.model);
  if (a.o_distractors->count()) set_config_value(&cfg, "distractors", a.distractors);
  if (a.o_dummy->count()) set_config_value(&cfg, "dummy_types", a.dummy_types);
  if (a.o_steps->count()) set_config_value(&cfg, "steps", std::to_string(a.steps));
  if (a.o_seed->count()) set_config_value(&cfg, "seed", std::to_string(a.seed));
  if (a.o_threads->count()) set_config_value(&cfg, "threads", std::to_string(a.threads));
  for (const std::string& o : a.overrides) apply_override(&cfg, o);
  cfg.validate();
  TrainOptions opts;
  opts.out_dir = a.out;
  const TrainResult r = train(cfg, opts);
  std::printf("trained %s on task %s for %lld env steps (%lld episodes, %.1f s); training SR over the last %d "
              "episodes %.3f\ncheckpoint: %s\n",
              cfg.model.c_str(), cfg.task.c_str(), static_cast<long long>(r.counters.env_steps),
              static_cast<long long>(r.counters.episodes), r.counters.wall_seconds, cfg.sr_window,
              r.window_success_rate, std::filesystem::absolute(opts.out_dir / "checkpoint.pt").c_str());
}

struct EvalArgs {
  std::string checkpoint, distractors, dummy_types;
  long long episodes = 1000, seed = 0;
  int threads = 0;
  bool sample = false;
  CLI::Option *o_distractors, *o_dummy;
};

void run_eval(const EvalArgs& a) {
  if (a.episodes < 1) throw std::invalid_argument("--episodes must be at least 1");
  if (a.seed < 0 || a.seed >= (1ll << 31)) throw std::invalid_argument("--seed must be in 0..2^31-1");
  LoadedCheckpoint ck = load_checkpoint(a.checkpoint);
  TrainConfig cfg = ck.meta.config;  // the task the model was trained on, unless overridden
  if (a.o_distractors->count()) set_config_value(&cfg, "distractors", a.distractors);
  if (a.o_dummy->count()) set_config_value(&cfg, "dummy_types", a.dummy_types);
  cfg.env2d.validate();
  set_torch_threads(a.threads);
  const EvalResult r = evaluate(ck.model, cfg, a.episodes, static_cast<uint64_t>(a.seed), a.sample);
  const nlohmann::json out = {{"success_rate", r.success_rate},
                              {"std_error", r.std_error},
                              {"episodes", r.episodes},
                              {"seed", a.seed},
                              {"policy", a.sample ? "sample" : "greedy"},
                              {"model", cfg.model},
                              {"task", cfg.task},
                              {"distractors", cfg.distractors},
                              {"dummy_types", cfg.dummy_types},
                              {"trained_env_steps", ck.meta.counters.env_steps},
                              {"checkpoint", a.checkpoint}};
  std::printf("%s\n", out.dump().c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* c = app.add_subcommand("train", "Train a policy with PPO");
  c->add_option("--config", a->config_file, "JSON object of config keys");
  a->o_task = c->add_option("--task", a->task, "Task: 2d");
  a->o_model = c->add_option("--model", a->model, "rgb, rgb_sg, rgb_sg_td, rgb_sg_ln, sg, sg_td, sg_ln");
  a->o_distractors = c->add_option("--distractors", a->distractors, "Distractor count range MIN:MAX");
  a->o_dummy = c->add_option("--dummy-types", a->dummy_types, "Distractor shape count or names");
  a->o_steps = c->add_option("--steps", a->steps, "Environment steps");
  a->o_seed = c->add_option("--seed", a->seed, "Run seed");
  a->o_threads = c->add_option("--threads", a->threads, "LibTorch threads (0 = all cores)");
  c->add_option("--out", a->out, "Run directory")->required();
  c->add_option("overrides", a->overrides, "key=value config overrides (applied last)");
  c->callback([a] { run_train(*a); });
}

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* c = app.add_subcommand("eval", "Evaluate a checkpoint on held-out episodes; prints JSON");
  c->add_option("--checkpoint", a->checkpoint, "checkpoint.pt of a training run")->required();
  c->add_option("--episodes", a->episodes, "Number of episodes");
  c->add_option("--seed", a->seed, "Evaluation seed (episodes never seen in training)");
  a->o_distractors = c->add_option("--distractors", a->distractors, "Override the trained distractor range");
  a->o_dummy = c->add_option("--dummy-types", a->dummy_types, "Override the trained dummy types");
  c->add_option("--threads", a->threads, "LibTorch threads (0 = all cores)");
  c->add_flag("--sample", a->sample, "Sample actions instead of taking the most likely");
  c->callback([a] { run_eval(*a); });
}

}  // namespace relnav::cli
