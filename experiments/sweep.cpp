#include "experiments/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "sim/base/file_io.h"
#include "sim/base/stop_signals.h"
#include "sim/base/thread_pool.h"

extern char** environ;

namespace relnav::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) { g_stop_signal = sig; }

// While one lives, SIGINT and SIGTERM only set g_stop_signal; the handlers
// from before come back with its end.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    set_stop_signals_blocked(false);  // a stop that came while starting arrives now
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_{};
};

enum class Phase { kPending, kTrain, kEval, kDone, kSkipped, kFailed };

struct RunState {
  const SweepRun* run = nullptr;
  Phase phase = Phase::kPending;
  pid_t pid = -1;
  bool resume = false;      // unchanged config and a checkpoint.pt to go on from
  bool evals_only = false;  // trained and evaluated; snapshots left to evaluate
  std::string evaluating;   // the snapshot being evaluated ("step_N"), "" for the final checkpoint
  std::string note;         // SR when done, reason when failed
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

std::string clock_text(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  std::snprintf(buf, sizeof buf, t >= 3600 ? "%ldh%02ldm" : "%ldm%02lds", t >= 3600 ? t / 3600 : t / 60,
                t >= 3600 ? (t / 60) % 60 : t % 60);
  return buf;
}

std::string status_text(const RunState& s) {
  switch (s.phase) {
    case Phase::kPending: return "pending";
    case Phase::kTrain: {
      const int64_t done = last_logged_steps(s.run->dir);
      return "training " + std::to_string(s.run->steps ? 100 * done / s.run->steps : 0) + "%";
    }
    case Phase::kEval: return s.evaluating.empty() ? "evaluating" : "evaluating snapshot " + s.evaluating;
    case Phase::kDone: return "done, " + s.note;
    case Phase::kSkipped: return "finished before";
    case Phase::kFailed: return "FAILED: " + s.note;
  }
  return "";
}

// How a child ended: "exit code N" or "killed by signal N".
std::string exit_text(int status) {
  return WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status))
                           : "killed by signal " + std::to_string(WTERMSIG(status));
}

// The sweep's runs as child processes: each trains, then evaluates, at most
// `jobs` at a time, with a progress display on stderr.
class LocalSweep {
 public:
  LocalSweep(const SweepSpec& spec, const fs::path& relnav_exe, const SrunLaunch* srun)
      : spec_(spec), exe_(relnav_exe), srun_(srun), jobs_(spec.jobs > 0 ? spec.jobs : num_cores()) {}

  void plan();
  SweepOutcome run();

 private:
  void forward_signal();
  void start_pending();
  void start_train(RunState& s);
  void start_eval(RunState& s);
  void finish(RunState& s);
  void on_exit(pid_t pid, int status);
  void on_stopped(RunState& s);
  void on_evaluated(RunState& s);
  void fail(RunState& s, const std::string& why);
  void print_progress(bool final_print);
  std::string progress_head(bool final_print) const;

  const SweepSpec& spec_;
  const fs::path exe_;
  const SrunLaunch* srun_;
  const int jobs_;
  std::vector<RunState> states_;
  SweepOutcome outcome_;
  int64_t total_steps_ = 0, skipped_steps_ = 0;
  bool tty_ = false;
  Clock::time_point t0_, last_print_;
  int drawn_lines_ = 0;  // lines of the last progress display, redrawn over
  size_t next_ = 0;      // the next run to start
  int running_ = 0;
  bool forwarded_ = false;
};

// Which runs are finished, which resume and which start again; says so.
void LocalSweep::plan() {
  states_.resize(spec_.runs.size());
  for (size_t i = 0; i < spec_.runs.size(); ++i) {
    const SweepRun& r = spec_.runs[i];
    states_[i].run = &r;
    total_steps_ += r.steps;
    const std::string have = recorded_config(r);
    const bool same = records_run(r, have);
    if (finished_with(r, have)) {
      states_[i].phase = Phase::kSkipped;
      ++outcome_.skipped;
      skipped_steps_ += r.steps;
    } else if (same && fs::exists(r.dir / "eval.json")) {
      states_[i].evals_only = true;
      std::fprintf(stderr, "[sweep] %s: trained and evaluated; evaluating its snapshots\n", r.id.c_str());
    } else if (!have.empty()) {
      states_[i].resume = same && fs::exists(r.dir / "checkpoint.pt");
      std::fprintf(stderr, "[sweep] %s: %s\n", r.id.c_str(),
                   !same               ? "config changed, starting it again"
                   : states_[i].resume ? "unfinished, resuming from its checkpoint"
                                       : "unfinished, starting it again");
    }
  }
  std::fprintf(stderr, "[sweep] %s: %zu runs (%d finished before), %d at a time, into %s\n", spec_.name.c_str(),
               spec_.runs.size(), outcome_.skipped, jobs_, spec_.out.c_str());
}

// The wait loop: start what may start, reap what ended, redraw the progress.
SweepOutcome LocalSweep::run() {
  tty_ = ::isatty(STDERR_FILENO);
  t0_ = last_print_ = Clock::now();
  while (true) {
    if (g_stop_signal && !forwarded_) forward_signal();
    start_pending();
    if (running_ == 0) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      on_exit(pid, status);
      continue;  // reap every child that ended before sleeping
    }
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_print_).count() >= (tty_ ? 1.0 : 30.0)) {
      last_print_ = now;
      print_progress(false);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  print_progress(true);
  return outcome_;
}

// SIGINT or SIGTERM: passed on to every running child, once.
void LocalSweep::forward_signal() {
  forwarded_ = true;
  outcome_.interrupted = true;
  std::fprintf(stderr, "\n[sweep] signal %d: stopping; waiting for %d running runs\n", static_cast<int>(g_stop_signal),
               running_);
  for (RunState& s : states_)
    if (s.phase == Phase::kTrain || s.phase == Phase::kEval) ::kill(s.pid, g_stop_signal);
  drawn_lines_ = 0;
}

void LocalSweep::start_pending() {
  while (!g_stop_signal && running_ < jobs_ && next_ < states_.size()) {
    RunState& s = states_[next_++];
    if (s.phase != Phase::kPending) continue;
    try {
      if (s.evals_only) {
        ++running_;
        start_eval(s);
      } else {
        start_train(s);
      }
    } catch (const std::exception& e) {
      if (s.phase == Phase::kPending) ++running_;
      fail(s, e.what());
    }
  }
}

void LocalSweep::start_train(RunState& s) {
  const SweepRun& r = *s.run;
  fs::create_directories(r.dir);
  for (const char* stale : {"eval.json", "eval.json.tmp"}) fs::remove(r.dir / stale);
  std::vector<std::string> argv = {exe_.string(), "train", "--config", (r.dir / "run.json").string(), "--out",
                                   r.dir.string()};
  if (spec_.workers_per_run > 1 && srun_ == nullptr) {
    argv.push_back("--nproc");
    argv.push_back(std::to_string(spec_.workers_per_run));
  }
  if (s.resume) {
    argv.push_back("--resume");
  } else {
    fs::remove(r.dir / "log.txt");
    fs::remove_all(r.dir / "snapshots");  // an earlier config's
    fs::remove_all(r.dir / "evals");
    write_file_atomic(r.dir / "run.json", r.config.dump(2) + "\n");
  }
  s.pid = spawn(srun_ ? srun_train_command(spec_, *srun_, argv) : argv, r.dir / "log.txt", {});
  s.phase = Phase::kTrain;
  ++running_;
}

// The run's next evaluation: its snapshots' in order of steps, then the
// final checkpoint's (eval.json last, so that it marks the run finished).
void LocalSweep::start_eval(RunState& s) {
  const SweepRun& r = *s.run;
  const std::vector<fs::path> snapshots = unevaluated_snapshots(r);
  if (snapshots.empty() && fs::exists(r.dir / "eval.json")) return finish(s);
  fs::path checkpoint = r.dir / "checkpoint.pt", out = r.dir / "eval.json.tmp";
  s.evaluating.clear();
  if (!snapshots.empty()) {
    checkpoint = snapshots.front();
    s.evaluating = checkpoint.stem().string();
    fs::create_directories(r.dir / "evals");
    out = r.dir / "evals" / (s.evaluating + ".json.tmp");
  }
  std::vector<std::string> args{exe_.string(), "eval", "--checkpoint", checkpoint.string(), "--episodes",
                                 std::to_string(spec_.eval_episodes), "--seed", std::to_string(spec_.eval_seed),
                                 "--threads", std::to_string(spec_.threads_per_run)};
  if (spec_.eval_sample) args.push_back("--sample");
  s.pid = spawn(args, r.dir / "log.txt", out);
  s.phase = Phase::kEval;
}

// The child `pid` ended with `status`: its run evaluates next, is done, has
// failed, or was stopped.
void LocalSweep::on_exit(pid_t pid, int status) {
  for (RunState& s : states_) {
    if (s.pid != pid || (s.phase != Phase::kTrain && s.phase != Phase::kEval)) continue;
    s.pid = -1;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    // Stopped by us, or by a signal of its own (Slurm's time limit reaching
    // an srun step): it resumes from its checkpoint next time.
    const bool stopped = g_stop_signal || (s.phase == Phase::kTrain && WIFEXITED(status) && WEXITSTATUS(status) == 130);
    if (stopped) {
      on_stopped(s);
    } else if (!ok) {
      fail(s, std::string(s.phase == Phase::kTrain ? "training" : "evaluation") + " ended with " + exit_text(status));
    } else if (s.phase == Phase::kTrain) {
      try {
        start_eval(s);
      } catch (const std::exception& e) {
        fail(s, e.what());
      }
    } else {
      on_evaluated(s);
    }
  }
}

void LocalSweep::on_stopped(RunState& s) {
  --running_;
  s.phase = Phase::kPending;
  s.note = "stopped";
  if (!g_stop_signal) {
    outcome_.interrupted = true;
    std::fprintf(stderr, "%s[sweep] %s: training was stopped by a signal; rerun to resume it\n", tty_ ? "\n" : "",
                 s.run->id.c_str());
    drawn_lines_ = 0;
  }
}

// The evaluation's output becomes a snapshot's evals/step_N.json, and the
// next evaluation starts, or the run's eval.json: the run is done.
void LocalSweep::on_evaluated(RunState& s) {
  const fs::path dest = s.evaluating.empty() ? s.run->dir / "eval.json"
                                             : s.run->dir / "evals" / (s.evaluating + ".json");
  const fs::path tmp = dest.string() + ".tmp";
  try {
    const json e = json::parse(read_file(tmp));
    char buf[64];
    std::snprintf(buf, sizeof buf, "SR %.3f", e.at("success_rate").get<double>());
    if (s.evaluating.empty()) s.note = buf;
    fs::rename(tmp, dest);
  } catch (const std::exception& e) {
    return fail(s, std::string("unreadable evaluation output (") + e.what() + ")");
  }
  if (s.evaluating.empty()) return finish(s);
  try {
    start_eval(s);
  } catch (const std::exception& e) {
    fail(s, e.what());
  }
}

void LocalSweep::finish(RunState& s) {
  s.phase = Phase::kDone;
  ++outcome_.done;
  --running_;
  if (s.evals_only) s.note = "snapshots evaluated";
  if (!tty_) std::fprintf(stderr, "[sweep] done %s: %s\n", s.run->id.c_str(), s.note.c_str());
}

void LocalSweep::fail(RunState& s, const std::string& why) {
  s.phase = Phase::kFailed;
  s.note = why;
  ++outcome_.failed;
  --running_;
  std::fprintf(stderr, "%s[sweep] FAILED %s: %s; end of %s:\n%s", tty_ ? "\n" : "", s.run->id.c_str(), why.c_str(),
               (s.run->dir / "log.txt").c_str(), last_lines(s.run->dir / "log.txt", 5).c_str());
  drawn_lines_ = 0;
}

// "[sweep] F/N finished, R running, X failed; elapsed T, ETA T".
std::string LocalSweep::progress_head(bool final_print) const {
  int64_t steps_now = 0;
  for (const RunState& s : states_) {
    if (s.phase == Phase::kDone || s.phase == Phase::kEval) steps_now += s.run->steps;
    if (s.phase == Phase::kTrain) steps_now += last_logged_steps(s.run->dir);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
  const int64_t todo = total_steps_ - skipped_steps_;
  const double rate = steps_now / std::max(wall, 1e-9);
  const std::string eta = steps_now > 0 ? clock_text((todo - steps_now) / rate) : "?";
  int finished = outcome_.skipped;
  for (const RunState& s : states_) finished += s.phase == Phase::kDone;
  char head[256];
  std::snprintf(head, sizeof head, "[sweep] %d/%zu finished, %d running, %d failed; elapsed %s, ETA %s", finished,
                states_.size(), running_, outcome_.failed, clock_text(wall).c_str(),
                final_print ? "0m00s" : eta.c_str());
  return head;
}

// One line when stderr is not a terminal; else the head and a line per run,
// drawn over the last display.
void LocalSweep::print_progress(bool final_print) {
  const std::string head = progress_head(final_print);
  if (!tty_) {
    std::fprintf(stderr, "%s\n", head.c_str());
    return;
  }
  std::string text;
  for (int k = 0; k < drawn_lines_; ++k) text += "\x1b[1A\x1b[2K";  // up one line, clear it
  text += head + "\n";
  int lines = 1;
  for (const RunState& s : states_) {
    if (s.phase == Phase::kSkipped) continue;
    text += "  " + s.run->id + std::string(s.run->id.size() < 36 ? 36 - s.run->id.size() : 1, ' ') +
            status_text(s) + "\n";
    ++lines;
  }
  std::fputs(text.c_str(), stderr);
  drawn_lines_ = lines;
}

}  // namespace

SweepOutcome run_sweep(const SweepSpec& spec, const fs::path& relnav_exe, const SrunLaunch* srun) {
  ensure_writable_dir(spec.out);
  LocalSweep sweep(spec, relnav_exe, srun);
  sweep.plan();
  const StopSignals signals;
  return sweep.run();
}

}  // namespace relnav::experiments
