#include "experiments/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "policy/train_config.h"
#include "sim/io/file_io.h"
#include "sim/env/json_strict.h"
#include "sim/env/thread_pool.h"
#include "sim/env/limits.h"

extern char** environ;

namespace relnav::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw std::invalid_argument("sweep " + file.string() + ": " + what);
}

// j[key] (or `fallback` when absent) as an integer in lo..hi: a JSON number
// outside int's range would otherwise be truncated.
long long bounded_int(const fs::path& file, const json& j, const std::string& key, long long fallback, long long lo,
                      long long hi, const std::string& where) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  const bool whole = v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  const double d = v.is_number() ? v.get<double>() : 0;
  if (!whole || d < static_cast<double>(lo) || d > static_cast<double>(hi) ||
      (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)))
    bad(file, where + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", not " +
                  printable(v.dump()));
  return v.is_number_unsigned() ? static_cast<long long>(v.get<unsigned long long>()) : v.get<long long>();
}

// Merges the keys of `layer` over `base`; both must be objects of config keys.
void merge_into(json* base, const json& layer, const fs::path& file, const std::string& where) {
  if (layer.is_null()) return;
  if (!layer.is_object()) bad(file, where + " must be an object of config keys");
  for (auto it = layer.begin(); it != layer.end(); ++it) (*base)[it.key()] = it.value();
}

// Setting and model names become folder names. Returns what is wrong, or "".
std::string folder_name_problem(const std::string& what, const std::string& s) {
  if (s.empty() || s == "." || s == "..") return what + " name '" + s + "' is not a folder name";
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return what + " name '" + s + "' may hold only letters, digits, '_', '-' and '.'";
  return "";
}

}  // namespace

SweepSpec load_sweep(const fs::path& file, const fs::path& out_override) {
  json j;
  try {
    j = parse_json_strict(read_file(file));
  } catch (const std::invalid_argument& e) {
    bad(file, e.what());
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  if (!j.is_object()) bad(file, "must be a JSON object");
  static const char* known[] = {"name",   "out",      "jobs",   "threads_per_run", "workers_per_run", "slurm",
                                "eval",   "common",   "settings", "models",        "seeds",           "per_model"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok |= it.key() == k;
    if (!ok) bad(file, "unknown field '" + it.key() + "'");
  }
  SweepSpec spec;
  const fs::path base = file.parent_path();
  try {
    spec.name = j.value("name", file.stem().string());
    if (!out_override.empty())
      spec.out = out_override;
    else if (j.contains("out"))
      spec.out = base / j.at("out").get<std::string>();
    else
      bad(file, "no \"out\" folder (give one in the file or with --out)");
    spec.jobs = static_cast<int>(bounded_int(file, j, "jobs", 0, 0, kMaxThreads, "jobs (0: one per core)"));
    spec.threads_per_run =
        static_cast<int>(bounded_int(file, j, "threads_per_run", 1, 0, kMaxThreads, "threads_per_run (0: all cores)"));
    spec.workers_per_run = static_cast<int>(bounded_int(file, j, "workers_per_run", 1, 1, kMaxThreads, "workers_per_run"));
    if (j.contains("slurm")) {
      const json& sl = j.at("slurm");
      if (!sl.is_object()) bad(file, "slurm must be an object of sbatch settings");
      for (auto it = sl.begin(); it != sl.end(); ++it)
        if (it.key() != "nodes" && it.key() != "cpus_per_task" && it.key() != "time" &&
            it.key() != "stop_before_limit_s" && it.key() != "partition" && it.key() != "account" && it.key() != "mem")
          bad(file, "unknown field 'slurm." + it.key() +
                        "' (nodes, cpus_per_task, time, stop_before_limit_s, partition, account, mem)");
      spec.slurm.nodes = static_cast<int>(bounded_int(file, sl, "nodes", 1, 1, 4096, "slurm.nodes"));
      if (spec.workers_per_run % spec.slurm.nodes != 0)
        bad(file, "slurm.nodes (" + std::to_string(spec.slurm.nodes) + ") must divide workers_per_run (" +
                      std::to_string(spec.workers_per_run) + "): each node runs workers_per_run / nodes workers");
      spec.slurm.cpus_per_task = static_cast<int>(bounded_int(file, sl, "cpus_per_task", 0, 0, 4096, "slurm.cpus_per_task"));
      spec.slurm.stop_before_limit_s = static_cast<int>(
          bounded_int(file, sl, "stop_before_limit_s", 120, 0, 65535, "slurm.stop_before_limit_s"));
      // What goes into an #SBATCH line: no spaces, quotes or line breaks.
      auto word = [&](const char* key, std::string* to, const char* allowed, const char* shape) {
        if (!sl.contains(key)) return;
        if (!sl.at(key).is_string()) bad(file, std::string("slurm.") + key + " must be a string (" + shape + ")");
        const std::string v = sl.at(key).get<std::string>();
        bool ok = !v.empty();
        for (char c : v) ok &= std::isalnum(static_cast<unsigned char>(c)) || std::strchr(allowed, c) != nullptr;
        if (!ok) bad(file, std::string("slurm.") + key + " '" + printable(v) + "' is not " + shape);
        *to = v;
      };
      word("time", &spec.slurm.time, ":-", "a Slurm time such as 04:00:00 or 1-12:00:00");
      word("partition", &spec.slurm.partition, "_-.,", "a partition name");
      word("account", &spec.slurm.account, "_-.", "an account name");
      word("mem", &spec.slurm.mem, "", "a memory size such as 8G");
    }
    if (j.contains("eval")) {
      const json& e = j.at("eval");
      if (!e.is_object()) bad(file, "eval must be an object {\"episodes\": N, \"seed\": S}");
      spec.eval_episodes = static_cast<decltype(spec.eval_episodes)>(
          bounded_int(file, e, "episodes", spec.eval_episodes, 1, 10'000'000, "eval.episodes"));
      spec.eval_seed = static_cast<decltype(spec.eval_seed)>(
          bounded_int(file, e, "seed", spec.eval_seed, 0, (1ll << 31) - 1, "eval.seed"));
    }
    if (!j.contains("models") || !j.at("models").is_array() || j.at("models").empty())
      bad(file, "models must be a non-empty list of model names");
    if (!j.contains("seeds") || !j.at("seeds").is_array() || j.at("seeds").empty())
      bad(file, "seeds must be a non-empty list of run seeds");
    // Two equal entries would be one run folder trained twice.
    for (const char* list : {"models", "seeds"}) {
      const json& items = j.at(list);
      for (size_t a = 0; a < items.size(); ++a)
        for (size_t b = a + 1; b < items.size(); ++b)
          if (items[a] == items[b]) bad(file, std::string(list) + ": " + items[a].dump() + " is listed twice");
    }
    json settings = j.value("settings", json::object({{"default", json::object()}}));
    if (!settings.is_object() || settings.empty()) bad(file, "settings must be an object of named setting objects");
    const json per_model = j.value("per_model", json::object());
    if (!per_model.is_object()) bad(file, "per_model must be an object keyed by model name");
    for (auto s = settings.begin(); s != settings.end(); ++s) {
      if (const std::string why = folder_name_problem("setting", s.key()); !why.empty()) bad(file, why);
      for (const json& m : j.at("models")) {
        if (!m.is_string()) bad(file, "models must be strings");
        for (const json& sd : j.at("seeds")) {
          if (!sd.is_number_unsigned()) bad(file, "seeds must be non-negative integers");
          SweepRun r;
          r.setting = s.key();
          r.model = m.get<std::string>();
          if (const std::string why = folder_name_problem("model", r.model); !why.empty()) bad(file, why);
          r.seed = sd.get<uint64_t>();
          r.id = r.setting + "/" + r.model + "/seed" + std::to_string(r.seed);
          r.dir = spec.out / r.setting / r.model / ("seed" + std::to_string(r.seed));
          json cfg = json::object();
          merge_into(&cfg, j.value("common", json::object()), file, "common");
          merge_into(&cfg, s.value(), file, "settings." + s.key());
          // A name in models is a model, or a variant: a per_model entry
          // whose "model" says which model it configures ("rgbd_gru":
          // {"model": "rgbd", "memory": "gru"}).
          cfg["model"] = r.model;
          if (per_model.contains(r.model)) merge_into(&cfg, per_model.at(r.model), file, "per_model." + r.model);
          if (!cfg.at("model").is_string()) bad(file, "per_model." + r.model + ".model must be a model name");
          cfg["seed"] = r.seed;
          cfg["threads"] = spec.threads_per_run;
          TrainConfig tc;
          try {
            apply_json(&tc, cfg);
            tc.validate();
          } catch (const std::invalid_argument& e) {
            bad(file, "run " + r.id + ": " + e.what());
          }
          r.config = config_to_json(tc);
          r.steps = tc.steps;
          spec.runs.push_back(std::move(r));
        }
      }
    }
  } catch (const json::exception& e) {
    bad(file, std::string("wrong type of field (") + e.what() + ")");
  }
  // Seed by seed: a sweep stopped part way has every model with its first
  // seeds rather than the first models with all of theirs.
  const json& seeds = j.at("seeds");
  auto seed_rank = [&](uint64_t seed) {
    for (size_t k = 0; k < seeds.size(); ++k)
      if (seeds[k].get<uint64_t>() == seed) return k;
    return seeds.size();
  };
  std::stable_sort(spec.runs.begin(), spec.runs.end(),
                   [&](const SweepRun& x, const SweepRun& y) { return seed_rank(x.seed) < seed_rank(y.seed); });
  return spec;
}

namespace {

// The run.json a run folder holds, or "" when it has none.
std::string recorded_config(const SweepRun& r) {
  try {
    return read_file(r.dir / "run.json");
  } catch (const std::runtime_error&) {
    return "";
  }
}

bool finished_with(const SweepRun& r, const std::string& recorded) {
  return recorded == r.config.dump(2) + "\n" && fs::exists(r.dir / "eval.json");
}

}  // namespace

bool run_finished(const SweepRun& r) { return finished_with(r, recorded_config(r)); }

SweepSpec only_run(const SweepSpec& spec, const std::string& id) {
  SweepSpec one = spec;
  one.runs.clear();
  for (const SweepRun& r : spec.runs)
    if (r.id == id) one.runs.push_back(r);
  if (one.runs.empty()) throw std::invalid_argument("--only: sweep " + spec.name + " has no run '" + printable(id) + "'");
  one.jobs = 1;
  return one;
}

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {
int cpus_per_worker(const SweepSpec& spec) {
  return spec.slurm.cpus_per_task > 0 ? spec.slurm.cpus_per_task : std::max(1, spec.threads_per_run);
}
}  // namespace

SlurmJob write_slurm_job(const SweepSpec& spec, const fs::path& sweep_file, const fs::path& relnav_exe) {
  SlurmJob job;
  std::string ids;
  for (const SweepRun& r : spec.runs)
    if (!run_finished(r)) {
      ids += r.id + "\n";
      ++job.runs;
    }
  if (job.runs == 0) return job;
  ensure_writable_dir(spec.out / "slurm");
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&now));
  const fs::path dir = fs::absolute(spec.out / "slurm");
  const std::string base = spec.name + "-" + stamp;
  job.runs_file = dir / (base + ".runs");
  job.script = dir / (base + ".sbatch");
  const int cpus = cpus_per_worker(spec);
  const bool dd_ppo = spec.workers_per_run > 1;
  std::string s = "#!/bin/bash\n";
  s += "# relnav sweep " + spec.name + ": one array task per unfinished run (listed in " + job.runs_file.filename().string() +
       "); each trains (resuming from its checkpoint) and evaluates its run.\n";
  s += "#SBATCH --job-name=relnav-" + spec.name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(job.runs - 1) + "\n";
  if (dd_ppo)
    s += "#SBATCH --nodes=" + std::to_string(spec.slurm.nodes) + "\n#SBATCH --ntasks-per-node=" +
         std::to_string(spec.workers_per_run / spec.slurm.nodes) + "\n";
  else
    s += "#SBATCH --nodes=1\n#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n";
  s += "#SBATCH --time=" + spec.slurm.time + "\n";
  // Ahead of the limit the trainers get SIGTERM and stop with a checkpoint: a
  // run's srun tasks (a signal to srun would cancel its step), or the batch
  // shell, which passes it on to `relnav train`.
  if (spec.slurm.stop_before_limit_s > 0)
    s += std::string("#SBATCH --signal=") + (dd_ppo ? "" : "B:") + "TERM@" +
         std::to_string(spec.slurm.stop_before_limit_s) + "\n";
  if (!spec.slurm.partition.empty()) s += "#SBATCH --partition=" + spec.slurm.partition + "\n";
  if (!spec.slurm.account.empty()) s += "#SBATCH --account=" + spec.slurm.account + "\n";
  if (!spec.slurm.mem.empty()) s += "#SBATCH --mem=" + spec.slurm.mem + "\n";
  s += "#SBATCH --output=" + (dir / (base + "-%a.log")).string() + "\n";
  s += "set -euo pipefail\n";
  s += "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " + shell_quoted(job.runs_file) + ")\n";
  s += "exec " + shell_quoted(fs::absolute(relnav_exe)) + " sweep " + shell_quoted(fs::absolute(sweep_file)) +
       " --out " + shell_quoted(fs::absolute(spec.out)) + " --only \"$id\"" + (dd_ppo ? " --srun" : "") + "\n";
  write_file_atomic(job.runs_file, ids);
  write_file_atomic(job.script, s);
  fs::permissions(job.script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return job;
}

std::vector<std::string> srun_train_command(const SweepSpec& spec, const SrunLaunch& launch,
                                            const std::vector<std::string>& train_argv) {
  const int per_node = spec.workers_per_run / spec.slurm.nodes;
  const int cpus = cpus_per_worker(spec);
  std::vector<std::string> argv = {launch.srun,
                                   "--kill-on-bad-exit=1",
                                   "--nodes=" + std::to_string(spec.slurm.nodes),
                                   "--ntasks=" + std::to_string(spec.workers_per_run),
                                   "--ntasks-per-node=" + std::to_string(per_node),
                                   "--cpus-per-task=" + std::to_string(cpus),
                                   "bash",
                                   "-c",
                                   "export RANK=\"$SLURM_PROCID\" LOCAL_RANK=\"$SLURM_LOCALID\" WORLD_SIZE=" +
                                       std::to_string(spec.workers_per_run) +
                                       " LOCAL_WORLD_SIZE=" + std::to_string(per_node) +
                                       " MASTER_ADDR=" + shell_quoted(launch.master_addr) +
                                       " MASTER_PORT=" + std::to_string(launch.master_port) + "; exec \"$@\"",
                                   "relnav-worker"};
  argv.insert(argv.end(), train_argv.begin(), train_argv.end());
  return argv;
}

namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) { g_stop_signal = sig; }

enum class Phase { kPending, kTrain, kEval, kDone, kSkipped, kFailed };

struct RunState {
  const SweepRun* run = nullptr;
  Phase phase = Phase::kPending;
  pid_t pid = -1;
  bool resume = false;  // unchanged config and a checkpoint.pt to go on from
  std::string note;     // SR when done, reason when failed
};

// Starts `argv` with stdout and stderr appended to `log` (stdout to `out_file`
// instead, when given). Returns the child's pid.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log, const fs::path& out_file) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (out_file.empty())
    posix_spawn_file_actions_adddup2(&fa, STDERR_FILENO, STDOUT_FILENO);
  else
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

std::string last_lines(const fs::path& file, int n) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    // Progress lines redrawn with '\r' keep only their last state.
    const size_t cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) lines.push_back(line);
  }
  std::string out;
  for (size_t i = lines.size() > static_cast<size_t>(n) ? lines.size() - n : 0; i < lines.size(); ++i)
    out += "    " + lines[i] + "\n";
  return out;
}

// Env steps the run has logged so far (the last metrics.csv row).
int64_t logged_steps(const fs::path& dir) {
  std::ifstream in(dir / "metrics.csv");
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const size_t a = last.find(',');
  if (a == std::string::npos) return 0;
  const size_t b = last.find(',', a + 1);
  try {
    return std::stoll(last.substr(a + 1, b - a - 1));
  } catch (const std::exception&) {
    return 0;  // the header, or a row being written
  }
}

std::string clock_text(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  std::snprintf(buf, sizeof buf, t >= 3600 ? "%ldh%02ldm" : "%ldm%02lds", t >= 3600 ? t / 3600 : t / 60,
                t >= 3600 ? (t / 60) % 60 : t % 60);
  return buf;
}

}  // namespace

SweepOutcome run_sweep(const SweepSpec& spec, const fs::path& relnav_exe, const SrunLaunch* srun) {
  ensure_writable_dir(spec.out);
  const int jobs = spec.jobs > 0 ? spec.jobs : num_cores();
  std::vector<RunState> states(spec.runs.size());
  SweepOutcome outcome;
  int64_t total_steps = 0, skipped_steps = 0;
  for (size_t i = 0; i < spec.runs.size(); ++i) {
    const SweepRun& r = spec.runs[i];
    states[i].run = &r;
    total_steps += r.steps;
    const std::string want = r.config.dump(2) + "\n", have = recorded_config(r);
    if (finished_with(r, have)) {
      states[i].phase = Phase::kSkipped;
      ++outcome.skipped;
      skipped_steps += r.steps;
    } else if (!have.empty()) {
      states[i].resume = have == want && fs::exists(r.dir / "checkpoint.pt");
      std::fprintf(stderr, "[sweep] %s: %s\n", r.id.c_str(),
                   have != want ? "config changed, starting it again"
                                : states[i].resume ? "unfinished, resuming from its checkpoint"
                                                   : "unfinished, starting it again");
    }
  }
  std::fprintf(stderr, "[sweep] %s: %zu runs (%d finished before), %d at a time, into %s\n", spec.name.c_str(),
               spec.runs.size(), outcome.skipped, jobs, spec.out.c_str());

  g_stop_signal = 0;
  struct sigaction sa {}, old_int{}, old_term{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  const bool tty = ::isatty(STDERR_FILENO);
  const auto t0 = Clock::now();
  auto last_print = t0;
  int drawn_lines = 0;
  size_t next = 0;
  int running = 0;
  bool forwarded = false;

  auto start_train = [&](RunState& s) {
    const SweepRun& r = *s.run;
    fs::create_directories(r.dir);
    for (const char* stale : {"eval.json", "eval.json.tmp"}) fs::remove(r.dir / stale);
    std::vector<std::string> argv = {relnav_exe.string(), "train", "--config", (r.dir / "run.json").string(),
                                     "--out", r.dir.string()};
    if (spec.workers_per_run > 1 && srun == nullptr) {
      argv.push_back("--nproc");
      argv.push_back(std::to_string(spec.workers_per_run));
    }
    if (s.resume) {
      argv.push_back("--resume");
    } else {
      fs::remove(r.dir / "log.txt");
      write_file_atomic(r.dir / "run.json", r.config.dump(2) + "\n");
    }
    s.pid = spawn(srun ? srun_train_command(spec, *srun, argv) : argv, r.dir / "log.txt", {});
    s.phase = Phase::kTrain;
    ++running;
  };
  auto start_eval = [&](RunState& s) {
    const SweepRun& r = *s.run;
    s.pid = spawn({relnav_exe.string(), "eval", "--checkpoint", (r.dir / "checkpoint.pt").string(), "--episodes",
                   std::to_string(spec.eval_episodes), "--seed", std::to_string(spec.eval_seed), "--threads",
                   std::to_string(spec.threads_per_run)},
                  r.dir / "log.txt", r.dir / "eval.json.tmp");
    s.phase = Phase::kEval;
  };
  auto fail = [&](RunState& s, const std::string& why) {
    s.phase = Phase::kFailed;
    s.note = why;
    ++outcome.failed;
    --running;
    std::fprintf(stderr, "%s[sweep] FAILED %s: %s; end of %s:\n%s", tty ? "\n" : "", s.run->id.c_str(), why.c_str(),
                 (s.run->dir / "log.txt").c_str(), last_lines(s.run->dir / "log.txt", 5).c_str());
    drawn_lines = 0;
  };
  auto status_text = [](const RunState& s) -> std::string {
    switch (s.phase) {
      case Phase::kPending: return "pending";
      case Phase::kTrain: {
        const int64_t done = logged_steps(s.run->dir);
        return "training " + std::to_string(s.run->steps ? 100 * done / s.run->steps : 0) + "%";
      }
      case Phase::kEval: return "evaluating";
      case Phase::kDone: return "done, " + s.note;
      case Phase::kSkipped: return "finished before";
      case Phase::kFailed: return "FAILED: " + s.note;
    }
    return "";
  };
  auto print_progress = [&](bool final_print) {
    int64_t steps_now = 0;
    for (const RunState& s : states) {
      if (s.phase == Phase::kDone || s.phase == Phase::kEval) steps_now += s.run->steps;
      if (s.phase == Phase::kTrain) steps_now += logged_steps(s.run->dir);
    }
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const int64_t todo = total_steps - skipped_steps;
    const double rate = steps_now / std::max(wall, 1e-9);
    const std::string eta = steps_now > 0 ? clock_text((todo - steps_now) / rate) : "?";
    int finished = outcome.skipped;
    for (const RunState& s : states) finished += s.phase == Phase::kDone;
    char head[256];
    std::snprintf(head, sizeof head, "[sweep] %d/%zu finished, %d running, %d failed; elapsed %s, ETA %s", finished,
                  states.size(), running, outcome.failed, clock_text(wall).c_str(),
                  final_print ? "0m00s" : eta.c_str());
    if (!tty) {
      std::fprintf(stderr, "%s\n", head);
      return;
    }
    std::string text;
    for (int k = 0; k < drawn_lines; ++k) text += "\x1b[1A\x1b[2K";  // up one line, clear it
    text += std::string(head) + "\n";
    int lines = 1;
    for (const RunState& s : states) {
      if (s.phase == Phase::kSkipped) continue;
      text += "  " + s.run->id + std::string(s.run->id.size() < 36 ? 36 - s.run->id.size() : 1, ' ') +
              status_text(s) + "\n";
      ++lines;
    }
    std::fputs(text.c_str(), stderr);
    drawn_lines = lines;
  };

  while (true) {
    if (g_stop_signal && !forwarded) {
      forwarded = true;
      outcome.interrupted = true;
      std::fprintf(stderr, "\n[sweep] signal %d: stopping; waiting for %d running runs\n",
                   static_cast<int>(g_stop_signal), running);
      for (RunState& s : states)
        if (s.phase == Phase::kTrain || s.phase == Phase::kEval) ::kill(s.pid, g_stop_signal);
      drawn_lines = 0;
    }
    while (!g_stop_signal && running < jobs && next < states.size()) {
      RunState& s = states[next++];
      if (s.phase != Phase::kPending) continue;
      try {
        start_train(s);
      } catch (const std::exception& e) {
        ++running;
        fail(s, e.what());
      }
    }
    if (running == 0) break;

    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (RunState& s : states) {
        if (s.pid != pid || (s.phase != Phase::kTrain && s.phase != Phase::kEval)) continue;
        s.pid = -1;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        const std::string how = WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status))
                                                  : "killed by signal " + std::to_string(WTERMSIG(status));
        // Stopped by us, or by a signal of its own (Slurm's time limit reaching
        // an srun step): it resumes from its checkpoint next time.
        const bool stopped = g_stop_signal || (s.phase == Phase::kTrain && WIFEXITED(status) && WEXITSTATUS(status) == 130);
        if (stopped) {
          --running;
          s.phase = Phase::kPending;
          s.note = "stopped";
          if (!g_stop_signal) {
            outcome.interrupted = true;
            std::fprintf(stderr, "%s[sweep] %s: training was stopped by a signal; rerun to resume it\n", tty ? "\n" : "",
                         s.run->id.c_str());
            drawn_lines = 0;
          }
        } else if (s.phase == Phase::kTrain) {
          if (!ok) {
            fail(s, "training ended with " + how);
          } else {
            try {
              start_eval(s);
            } catch (const std::exception& e) {
              fail(s, e.what());
            }
          }
        } else {
          const fs::path tmp = s.run->dir / "eval.json.tmp";
          if (!ok) {
            fail(s, "evaluation ended with " + how);
            continue;
          }
          try {
            const json e = json::parse(read_file(tmp));
            char buf[64];
            std::snprintf(buf, sizeof buf, "SR %.3f", e.at("success_rate").get<double>());
            s.note = buf;
            fs::rename(tmp, s.run->dir / "eval.json");
            s.phase = Phase::kDone;
            ++outcome.done;
            --running;
            if (!tty) std::fprintf(stderr, "[sweep] done %s: %s\n", s.run->id.c_str(), buf);
          } catch (const std::exception& e) {
            fail(s, std::string("unreadable evaluation output (") + e.what() + ")");
          }
        }
      }
      continue;  // reap every child that ended before sleeping
    }
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_print).count() >= (tty ? 1.0 : 30.0)) {
      last_print = now;
      print_progress(false);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  print_progress(true);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return outcome;
}

}  // namespace relnav::experiments
