// relnav train / relnav eval: PPO training runs and held-out evaluation.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "cli/workers.h"
#include "experiments/scripted_eval.h"
#include "sim/base/json_strict.h"
#include "sim/base/local_port.h"
#include "sim/base/thread_pool.h"
#include "policy/checkpoint.h"
#include "policy/trainer.h"
#include "sim/base/file_io.h"
#include "sim/base/folder_lock.h"
#include "sim/base/stop_signals.h"
#include "sim/base/system_memory.h"

namespace relnav::cli {

namespace {

struct TrainArgs {
  std::string config_file, out;
  std::vector<std::string> overrides;
  // Flags that mirror config keys; applied only when given.
  std::string task, model, distractors, dummy_types;
  long long steps = 0, seed = 0;
  int threads = 0, nproc = 1;
  bool resume = false;
  CLI::Option *o_task, *o_model, *o_distractors, *o_dummy, *o_steps, *o_seed, *o_threads;
};

volatile std::sig_atomic_t g_stop = 0;
void on_stop(int) { g_stop = 1; }

nlohmann::json read_config_json(const std::string& file) {
  try {
    return read_json_file_strict(file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("config ") + e.what());
  }
}

// The task the layers name, the last one winning: the file's "task", --task,
// then task= overrides. Its defaults are what the keys apply to.
TaskConfig requested_task(const TrainArgs& a, const nlohmann::json& file) {
  TaskConfig task;
  if (file.is_object() && file.contains("task") && file.at("task").is_string()) {
    try {
      set_task_config_value(&task, "task", file.at("task").get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config " + a.config_file + ": " + e.what());
    }
  }
  if (a.o_task->count()) set_task_config_value(&task, "task", a.task);
  for (const std::string& o : a.overrides)
    if (o.rfind("task=", 0) == 0) set_task_config_value(&task, "task", o.substr(5));
  return task;
}

void apply_config_file(TrainConfig* cfg, const std::string& file, const nlohmann::json& j) {
  try {
    apply_json(cfg, j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("config " + file + ": " + e.what());
  }
}

// The task's defaults, then --config, the flags and key=value overrides.
TrainConfig config_from_flags(const TrainArgs& a) {
  const nlohmann::json file = a.config_file.empty() ? nlohmann::json::object() : read_config_json(a.config_file);
  TrainConfig cfg = default_config_for(requested_task(a, file));
  if (!a.config_file.empty()) apply_config_file(&cfg, a.config_file, file);
  if (a.o_task->count()) set_config_value(&cfg, "task", a.task);
  if (a.o_model->count()) set_config_value(&cfg, "model", a.model);
  if (a.o_distractors->count()) set_config_value(&cfg, "distractors", a.distractors);
  if (a.o_dummy->count()) set_config_value(&cfg, "dummy_types", a.dummy_types);
  if (a.o_steps->count()) set_config_value(&cfg, "steps", std::to_string(a.steps));
  if (a.o_seed->count()) set_config_value(&cfg, "seed", std::to_string(a.seed));
  if (a.o_threads->count()) set_config_value(&cfg, "threads", std::to_string(a.threads));
  for (const std::string& o : a.overrides) apply_override(&cfg, o);
  return cfg;
}

// The run's own config, from its checkpoint: anything else would be another
// run, and so would another number of workers.
TrainConfig config_for_resume(const TrainArgs& a, int workers) {
  for (const CLI::Option* o : {a.o_task, a.o_model, a.o_distractors, a.o_dummy, a.o_steps, a.o_seed})
    if (o->count()) throw std::invalid_argument("--resume continues the run in --out with its own config; drop " + o->get_name());
  if (!a.overrides.empty()) throw std::invalid_argument("--resume takes no key=value overrides");
  const CheckpointMeta meta = read_checkpoint_meta(std::filesystem::path(a.out) / "checkpoint.pt");
  const int saved = meta.extra.value("world_size", 1);
  if (saved != workers)
    throw std::invalid_argument("--resume: the run in " + a.out + " was trained by " + std::to_string(saved) +
                                " worker(s), not " + std::to_string(workers) +
                                (saved > 1 ? "; resume with --nproc " + std::to_string(saved) : std::string()));
  TrainConfig cfg = meta.config;
  // The folder's config.json and its checkpoint must be one run's: a
  // checkpoint copied in from another run would resume that run here.
  const std::filesystem::path recorded = std::filesystem::path(a.out) / "config.json";
  if (std::filesystem::exists(recorded)) {
    nlohmann::json mine = read_json_file_strict(recorded), theirs = config_to_json(cfg);
    try {
      mine = config_to_json(config_from_json(mine));  // older folders lack keys added since
    } catch (const std::invalid_argument&) {
    }
    mine.erase("threads");
    theirs.erase("threads");
    if (mine != theirs)
      throw std::invalid_argument("--resume: " + (std::filesystem::path(a.out) / "checkpoint.pt").string() +
                                  " is not the checkpoint of the run its config.json describes (task " +
                                  printable(mine.value("task", std::string("?"))) + ", model " +
                                  printable(mine.value("model", std::string("?"))) + " there; task " +
                                  theirs.value("task", std::string("?")) + ", model " +
                                  theirs.value("model", std::string("?")) + " in the checkpoint)");
  }
  if (!a.config_file.empty()) {
    const nlohmann::json j = read_config_json(a.config_file);
    TrainConfig given;
    try {
      given = config_from_json(j);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config " + a.config_file + ": " + e.what());
    }
    given.threads = cfg.threads;
    if (config_to_json(given) != config_to_json(cfg))
      throw std::invalid_argument("--resume: " + a.config_file + " is not the config of the run in " + a.out);
  }
  if (a.o_threads->count()) cfg.threads = a.threads;
  return cfg;
}

// Once per process, at the start of run_train: a stop that arrives later,
// while loading, must survive until training reads it.
void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop;  // only sets the flag: training reads it between updates, the launcher in its wait loop
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  set_stop_signals_blocked(false);  // a stop that came while starting arrives now
}

// Set in the workers `--nproc` starts.
constexpr const char* kWorkerMark = "RELNAV_NPROC_WORKER";

// This process's own command line, to start the workers with.
std::vector<std::string> own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (size_t at = 0; at < all.size();) {
    const size_t end = all.find('\0', at);
    args.push_back(all.substr(at, end - at));
    at = end == std::string::npos ? all.size() : end + 1;
  }
  if (args.empty()) throw std::runtime_error("--nproc: cannot read /proc/self/cmdline");
  return args;
}

// Starts `nproc` workers of this same command on this machine, in torchrun's
// environment convention, forwards SIGINT/SIGTERM to them and waits for all.
// Returns 0 when all succeeded, else the first failing worker's status (130
// when they were stopped).
int launch_workers(int nproc) {
  const std::vector<std::string> args = own_command_line();
  const int port = free_local_port();
  std::vector<std::string> env_base;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e, key = kv.substr(0, kv.find('='));
    if (key != "RANK" && key != "WORLD_SIZE" && key != "LOCAL_RANK" && key != "LOCAL_WORLD_SIZE" &&
        key != "MASTER_ADDR" && key != "MASTER_PORT" && key != kWorkerMark)
      env_base.push_back(kv);
  }
  std::vector<pid_t> pids;
  std::vector<int> stderr_fds;
  const auto abandon = [&] {
    for (pid_t p : pids) ::kill(p, SIGKILL);
    for (pid_t p : pids) ::waitpid(p, nullptr, 0);
    for (int fd : stderr_fds) ::close(fd);
  };
  for (int r = 0; r < nproc; ++r) {
    std::vector<std::string> env = env_base;
    for (const std::string& kv :
         {"RANK=" + std::to_string(r), "WORLD_SIZE=" + std::to_string(nproc), "LOCAL_RANK=" + std::to_string(r),
          "LOCAL_WORLD_SIZE=" + std::to_string(nproc), std::string("MASTER_ADDR=127.0.0.1"),
          "MASTER_PORT=" + std::to_string(port), std::string(kWorkerMark) + "=1"})
      env.push_back(kv);
    std::vector<char*> argv, envp;
    for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
    for (const std::string& s : env) envp.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    envp.push_back(nullptr);
    // Its stderr through a pipe: the launcher passes its lines on and keeps
    // the run's error to one line.
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      abandon();
      throw std::runtime_error(std::string("--nproc: cannot make a pipe: ") + std::strerror(errno));
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
    pid_t pid = 0;
    const int err = ::posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    if (err != 0) {
      ::close(fds[0]);
      abandon();
      throw std::runtime_error("--nproc: cannot start worker " + std::to_string(r) + ": " + std::strerror(err));
    }
    pids.push_back(pid);
    stderr_fds.push_back(fds[0]);
  }
  WorkerWait how;
  how.stop_requested = [] { return g_stop != 0; };
  how.stderr_fds = stderr_fds;
  const WorkersEnded ended = wait_for_workers(pids, how);
  for (int fd : stderr_fds) ::close(fd);
  if (!ended.error_line.empty()) std::fprintf(stderr, "%s\n", ended.error_line.c_str());
  return ended.result;
}

// What `processes` runs of `cfg` would hold, against what this machine has
// left: refused in one line before anything is written.
void check_fits_memory(const TrainConfig& cfg, int processes) {
  const TrainConfig::MemoryEstimate m = cfg.memory_estimate();
  const std::string workers = processes > 1 ? std::to_string(processes) + " workers x: " : "";
  check_memory_fits(m.total() * processes, "this run needs",
                    " (" + workers + "rollout " + gib_text(m.rollout) + ", envs " + gib_text(m.envs) + ", learner " +
                        gib_text(m.learner) + ", base " + gib_text(m.base) + " GiB)",
                    "; lower num_envs, num_steps or width/height, or raise num_minibatches");
}

void run_train(const TrainArgs& a) {
  // From the start: a stop before the workers run stops the launch; one
  // while they join ends them, with status 130.
  catch_stop_signals();
  const DistConfig dist = DistConfig::from_env();
  const bool launcher = a.nproc > 1 && std::getenv(kWorkerMark) == nullptr;
  if (launcher && std::getenv("RANK") != nullptr)
    throw std::invalid_argument("--nproc starts its own workers; under torchrun or srun (RANK is set) leave it out");
  if (!launcher && std::getenv(kWorkerMark) != nullptr && dist.world_size != a.nproc)
    throw std::invalid_argument("--nproc " + std::to_string(a.nproc) + " but WORLD_SIZE=" + std::to_string(dist.world_size));
  // One writer per run folder: rank 0, unless --nproc's launcher locked it
  // for its workers. A resumed run's folder is locked before its checkpoint
  // is read; a new run's once it exists (TrainOptions::claim_out_dir).
  std::optional<FolderLock> lock;
  const bool writer = dist.rank == 0 && std::getenv(kWorkerMark) == nullptr;
  if (writer && a.resume && std::filesystem::is_directory(a.out)) lock.emplace(a.out);
  TrainConfig cfg = a.resume ? config_for_resume(a, launcher ? a.nproc : dist.world_size) : config_from_flags(a);
  cfg.validate();
  if (std::getenv(kWorkerMark) == nullptr) check_fits_memory(cfg, launcher ? a.nproc : 1);
  if (launcher) {
    // What every worker would refuse alike is refused here, once.
    if (!a.resume) (void)build_model(cfg);
    ensure_writable_dir(a.out);
    if (!lock) lock.emplace(a.out);  // for its workers, which leave it to the launcher
    if (g_stop) throw CLI::RuntimeError(130);
    const int code = launch_workers(a.nproc);
    if (code != 0) throw CLI::RuntimeError(code);
    return;
  }
  TrainOptions opts;
  if (writer) opts.claim_out_dir = [&] {
    if (!lock) lock.emplace(a.out);
  };
  opts.out_dir = a.out;
  opts.resume = a.resume;
  opts.dist = dist;
  // SIGINT / SIGTERM: finish the update, save checkpoint.pt, stop (every worker at the same update).
  opts.should_stop = [] { return g_stop != 0; };
  TrainResult r;
  try {
    r = train(cfg, opts);
  } catch (const std::exception&) {
    if (g_stop) throw CLI::RuntimeError(130);  // stopped while joining: an interrupted connect, not an error
    throw;
  }
  if (dist.rank != 0) {  // rank 0 reports for the job
    if (r.stopped) throw CLI::RuntimeError(130);
    return;
  }
  if (r.stopped) {
    std::printf("stopped at %lld of %lld env steps; checkpoint: %s\nresume with: relnav train --resume --out %s\n",
                static_cast<long long>(r.counters.env_steps), static_cast<long long>(cfg.steps),
                std::filesystem::absolute(opts.out_dir / "checkpoint.pt").c_str(), a.out.c_str());
    std::fflush(stdout);
    throw CLI::RuntimeError(130);
  }
  const std::string on_workers = r.workers > 1 ? " on " + std::to_string(r.workers) + " workers" : "";
  std::printf("trained %s on task %s for %lld env steps%s (%lld episodes, %.1f s); training SR over the last %d "
              "episodes%s %.3f\ncheckpoint: %s\nweights digest: %016llx\n",
              cfg.model.c_str(), task_name(cfg.task.kind), static_cast<long long>(r.counters.env_steps),
              on_workers.c_str(), static_cast<long long>(r.counters.episodes), r.counters.wall_seconds, cfg.sr_window,
              r.workers > 1 ? " of each worker" : "", r.window_success_rate,
              std::filesystem::absolute(opts.out_dir / "checkpoint.pt").c_str(),
              static_cast<unsigned long long>(r.weights_digest));
}

struct EvalArgs {
  std::string checkpoint, policy, distractors, dummy_types, task = "3d";
  std::vector<std::string> overrides;
  long long episodes = 1000, seed = 0;
  int threads = 0;
  bool sample = false;
  CLI::Option *o_distractors, *o_dummy, *o_task;
};

// {"target": n, "twin": n, ...}: how a navigation task's evaluation episodes ended.
nlohmann::json outcomes_json(const EvalResult& r) {
  nlohmann::json out = nlohmann::json::object();
  for (int o = 0; o < kNumOutcomes; ++o) out[outcome_name(static_cast<Outcome>(o))] = r.outcomes[static_cast<size_t>(o)];
  return out;
}

// The exploratory task's rooms (EvalResult): episodes that reached the goal's
// room, and the mean count of rooms entered.
void add_rooms_json(const EvalResult& r, nlohmann::json* out) {
  (*out)["goal_room_entered"] = r.goal_room_entered;
  (*out)["rooms_entered"] = r.rooms_entered;
}

// --policy random|oracle: the scripted navigation policies on --task (3d or
// explore) with the key=value overrides (furniture=shelf distractors=4 ...).
void run_scripted_eval(const EvalArgs& a) {
  if (a.policy != "random" && a.policy != "oracle")
    throw std::invalid_argument("--policy must be random or oracle, got '" + a.policy + "'");
  if (a.sample) throw std::invalid_argument("--sample applies to a checkpoint's policy, not --policy");
  TrainConfig cfg;
  if (a.task != "3d" && a.task != "explore")
    throw std::invalid_argument("--task: the scripted policies play the 3d and explore tasks, not '" + a.task + "'");
  cfg.task.kind = parse_task_kind(a.task);
  if (a.o_distractors->count()) set_config_value(&cfg, "distractors", a.distractors);
  if (a.o_dummy->count()) throw std::invalid_argument("--dummy-types: the scripted policies play the 3d and explore tasks");
  for (const std::string& o : a.overrides) {
    const std::string key = o.substr(0, o.find('='));
    bool task_key = false;
    for (const auto& k : task_config_keys()) task_key |= key == k.key;
    if (!task_key) throw std::invalid_argument("'" + o + "': --policy takes task keys only");
    apply_override(&cfg, o);
  }
  if (!cfg.task.has_navigation())
    throw std::invalid_argument("--policy: the scripted policies play the 3d and explore tasks");
  cfg.task.validate();
  const int threads = a.threads > 0 ? a.threads : num_cores();
  const experiments::ScriptedEvalResult r =
      experiments::evaluate_scripted_3d(cfg.task, a.policy, a.episodes, static_cast<uint64_t>(a.seed), threads);
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& f : r.failures)
    failures.push_back({{"episode", f.episode}, {"seed", f.seed}, {"outcome", outcome_name(f.outcome)},
                        {"steps", f.steps}});
  const Env3DConfig env = cfg.task.env_3d();
  nlohmann::json out = {{"success_rate", r.eval.success_rate},
                              {"std_error", r.eval.std_error},
                              {"episodes", r.eval.episodes},
                              {"seed", a.seed},
                              {"policy", a.policy},
                              {"task", task_name(cfg.task.kind)},
                              {"furniture", env.scene.furniture},
                              {"distractors", env.explore ? env.home.num_distractors : env.scene.num_distractors},
                              {"width", env.scene.width},
                              {"height", env.scene.height},
                              {"spl", r.eval.spl},
                              {"episode_length", r.eval.episode_length},
                              {"scene_redraws", r.redraws},
                              {"unsolvable_redraws", r.unsolvable_redraws},
                              {"outcomes", outcomes_json(r.eval)},
                              {"failures", failures}};
  if (env.explore) {
    out["rooms"] = cfg.task.rooms_text();
    add_rooms_json(r.eval, &out);
  }
  std::printf("%s\n", out.dump().c_str());
}

void run_eval(const EvalArgs& a) {
  if (a.episodes < 1) throw std::invalid_argument("--episodes must be at least 1");
  if (a.seed < 0 || a.seed >= (1ll << 31)) throw std::invalid_argument("--seed must be in 0..2^31-1");
  if (a.threads < 0) throw std::invalid_argument("--threads must be >= 0, got " + std::to_string(a.threads));
  if (a.checkpoint.empty() == a.policy.empty())
    throw std::invalid_argument("give exactly one of --checkpoint and --policy");
  if (!a.policy.empty()) return run_scripted_eval(a);
  if (a.o_task->count()) throw std::invalid_argument("--task goes with --policy: a checkpoint keeps its own task");
  if (!a.overrides.empty()) throw std::invalid_argument("key=value overrides go with --policy, not --checkpoint");
  LoadedCheckpoint ck = load_checkpoint(a.checkpoint);
  TrainConfig cfg = ck.meta.config;  // the task the model was trained on, unless overridden
  if (a.o_distractors->count()) set_config_value(&cfg, "distractors", a.distractors);
  if (a.o_dummy->count()) {
    if (cfg.task.has_navigation())
      throw std::invalid_argument("--dummy-types: the 2d task's setting, and " + a.checkpoint + " is a 3d model");
    set_config_value(&cfg, "dummy_types", a.dummy_types);
  }
  cfg.validate();
  TrainConfig batch = cfg;  // what evaluate() holds: one batch of envs, one step each
  batch.num_envs = cfg.task.eval_batch_envs();
  batch.num_steps = batch.num_minibatches = 1;
  check_fits_memory(batch, 1);
  set_torch_threads(a.threads);
  const EvalResult r = evaluate(ck.model, cfg, a.episodes, static_cast<uint64_t>(a.seed), a.sample);
  nlohmann::json out = {{"success_rate", r.success_rate},
                              {"std_error", r.std_error},
                              {"episodes", r.episodes},
                              {"seed", a.seed},
                              {"policy", a.sample ? "sample" : "greedy"},
                              {"model", cfg.model},
                              {"task", task_name(cfg.task.kind)},
                              {"distractors", cfg.task.distractors},
                              {"dummy_types", cfg.task.dummy_types},
                              {"trained_env_steps", ck.meta.counters.env_steps},
                              {"checkpoint", a.checkpoint}};
  if (cfg.task.has_navigation()) {
    out["spl"] = r.spl;
    out["episode_length"] = r.episode_length;
    out["outcomes"] = outcomes_json(r);
  }
  if (cfg.task.kind == TaskKind::kExplore) add_rooms_json(r, &out);
  std::printf("%s\n", out.dump().c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* c = app.add_subcommand("train", "Train a policy with PPO");
  c->add_option("--config", a->config_file, "JSON object of config keys");
  a->o_task = c->add_option("--task", a->task, "Task: 2d (one-step choice), 3d (navigate and choose) or explore (search a home)");
  a->o_model = c->add_option("--model", a->model, "rgb, rgb_sg, rgb_sg_td, rgb_sg_ln, sg, sg_td, sg_ln");
  a->o_distractors = c->add_option("--distractors", a->distractors, "Distractor count range MIN:MAX");
  a->o_dummy = c->add_option("--dummy-types", a->dummy_types, "Distractor shape count or names");
  a->o_steps = add_number_option(c, "--steps", &a->steps, "Environment steps");
  a->o_seed = add_number_option(c, "--seed", &a->seed, "Run seed");
  a->o_threads = add_number_option(c, "--threads", &a->threads, 0, kMaxThreads, "LibTorch threads (0 = all cores)");
  c->add_option("--out", a->out, "Run directory")->required();
  c->add_flag("--resume", a->resume, "Continue the run in --out from its checkpoint.pt");
  add_number_option(c, "--nproc", &a->nproc, 1, kMaxThreads,
                    "DD-PPO workers to start on this machine, num_envs envs each (without it: torchrun's RANK, "
                    "WORLD_SIZE, MASTER_ADDR, MASTER_PORT, if set)");
  c->add_option("overrides", a->overrides, "key=value config overrides (applied last)");
  c->callback([a] { run_train(*a); });
}

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* c = app.add_subcommand("eval", "Evaluate a checkpoint or a scripted 3D policy on held-out episodes; prints JSON");
  c->add_option("--checkpoint", a->checkpoint, "checkpoint.pt of a training run");
  c->add_option("--policy", a->policy, "Instead of a checkpoint, a scripted 3D policy: random or oracle");
  a->o_task = c->add_option("--task", a->task, "With --policy: 3d (the default) or explore");
  add_number_option(c, "--episodes", &a->episodes, 1LL, kMaxEvalEpisodes, "Number of episodes");
  add_number_option(c, "--seed", &a->seed, "Evaluation seed (episodes never seen in training)");
  a->o_distractors = c->add_option("--distractors", a->distractors, "Override the trained distractor range");
  a->o_dummy = c->add_option("--dummy-types", a->dummy_types, "Override the trained dummy types");
  add_number_option(c, "--threads", &a->threads, 0, kMaxThreads, "LibTorch threads (0 = all cores)");
  c->add_flag("--sample", a->sample, "Sample actions instead of taking the most likely");
  c->add_option("overrides", a->overrides, "With --policy: task key=value settings (task=3d furniture=shelf ...)");
  c->callback([a] { run_eval(*a); });
}

}  // namespace relnav::cli
