// relnav sweep / relnav report: grids of training runs and their summaries.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "experiments/report.h"
#include "experiments/report_tables.h"
#include "experiments/slurm_script.h"
#include "experiments/sweep.h"
#include "sim/base/env_var.h"
#include "sim/base/local_port.h"
#include "sim/base/file_io.h"
#include "sim/base/folder_lock.h"
#include "sim/base/stop_signals.h"
#include "sim/base/system_memory.h"
#include "sim/base/thread_pool.h"

namespace relnav::cli {

namespace {

using namespace experiments;

namespace fs = std::filesystem;

struct SweepArgs {
  std::string file, out, only;
  int jobs = -1;
  bool dry_run = false, slurm = false, srun = false;
  CLI::Option* o_only = nullptr;
};

// The first executable `name` on the PATH, or "".
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t at = 0; at <= dirs.size();) {
    const size_t end = std::min(dirs.find(':', at), dirs.size());
    const std::string d = dirs.substr(at, end - at);
    at = end + 1;
    if (d.empty()) continue;
    const std::string f = d + "/" + name;
    if (::access(f.c_str(), X_OK) == 0 && !fs::is_directory(f)) return f;
  }
  return "";
}

// --slurm: the job-array script of the unfinished runs, submitted unless --dry-run.
int submit_to_slurm(const SweepSpec& spec, const SweepArgs& a) {
  check_dir_creatable(spec.out);
  const std::string sbatch = find_on_path("sbatch");
  if (!a.dry_run && sbatch.empty())
    throw std::invalid_argument("--slurm: sbatch is not on the PATH (--dry-run writes the job script without submitting it)");
  const SlurmJob job = write_slurm_job(spec, a.file, fs::read_symlink("/proc/self/exe"));
  if (job.runs == 0) {
    std::printf("sweep %s: every run is finished; nothing to submit\n", spec.name.c_str());
    return 0;
  }
  if (a.dry_run) {
    std::printf("sweep %s: %d unfinished runs; job script %s (not submitted)\n", spec.name.c_str(), job.runs,
                job.script.c_str());
    return 0;
  }
  const std::string cmd = shell_quoted(sbatch) + " --parsable " + shell_quoted(job.script.string()) + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) throw std::runtime_error("--slurm: cannot run " + sbatch);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("--slurm: sbatch refused " + job.script.string() + ": " +
                             out.substr(0, out.find('\n')));
  std::printf("sweep %s: submitted Slurm job %s, %d array tasks (one per unfinished run); script %s\n",
              spec.name.c_str(), out.substr(0, out.find(';')).c_str(), job.runs, job.script.c_str());
  return 0;
}

// --srun: the launch of a run's workers inside the Slurm job this runs in.
SrunLaunch srun_launch() {
  if (std::getenv("SLURM_JOB_ID") == nullptr)
    throw std::invalid_argument("--srun: not inside a Slurm job (SLURM_JOB_ID is not set); it is for the --slurm job script");
  SrunLaunch l;
  l.srun = find_on_path("srun");
  if (l.srun.empty()) throw std::invalid_argument("--srun: srun is not on the PATH");
  if (const char* addr = std::getenv("MASTER_ADDR"); addr != nullptr && *addr != '\0') {
    l.master_addr = addr;
  } else {
    char host[256] = {};
    if (::gethostname(host, sizeof host - 1) != 0) throw std::runtime_error("--srun: cannot read this host's name");
    l.master_addr = host;
  }
  if (const char* port = std::getenv("MASTER_PORT"); port != nullptr && *port != '\0')
    l.master_port = static_cast<int>(env_int("MASTER_PORT", 0, 1, 65535));
  else
    l.master_port = free_local_port();
  return l;
}

struct ReportArgs {
  std::string dir, out, name = "summary", reference;
  bool no_plots = false;
  double sr_mark = 0.9;
};

// The report's own command line, for its page: the flags given, paths quoted
// for a shell where they need it.
std::string report_command_text(const ReportArgs& a) {
  auto q = [](const std::string& s) {
    const bool plain = !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_-./=:+,") == std::string::npos;
    return plain ? s : shell_quoted(s);
  };
  std::string cmd = "relnav report " + q(a.dir);
  if (!a.out.empty()) cmd += " --out " + q(a.out);
  if (a.name != ReportArgs().name) cmd += " --name " + q(a.name);
  if (!a.reference.empty()) cmd += " --reference " + q(a.reference);
  if (a.no_plots) cmd += " --no-plots";
  if (a.sr_mark != ReportArgs().sr_mark) cmd += " --sr-mark " + number_text("%g", a.sr_mark);
  return cmd;
}

// The `jobs` biggest unfinished runs at once, against the memory left here.
void check_sweep_fits_memory(const SweepSpec& spec) {
  std::vector<double> need;
  for (const SweepRun& r : spec.runs)
    if (!run_finished(r)) need.push_back(run_memory_estimate(r) * spec.workers_per_run);
  std::sort(need.rbegin(), need.rend());
  const size_t at_once = std::min(need.size(), static_cast<size_t>(spec.jobs > 0 ? spec.jobs : num_cores()));
  double total = 0;
  for (size_t i = 0; i < at_once; ++i) total += need[i];
  check_memory_fits(total, "sweep " + spec.name + ": " + std::to_string(at_once) + " runs at once need", "",
                    "; lower jobs or the runs' sizes");
}

int run_sweep_command(const SweepArgs& a) {
  if (a.slurm || a.dry_run) set_stop_signals_blocked(false);  // nothing to stop cleanly: the default
  SweepSpec spec = load_sweep(a.file, a.out);
  if (a.jobs >= 0) spec.jobs = a.jobs;
  if (a.o_only->count()) {
    if (a.only.empty()) throw std::invalid_argument("--only: empty run id (<setting>/<model>/seed<k>)");
    if (a.slurm) throw std::invalid_argument("--only runs one run here; --slurm submits the unfinished ones");
    spec = only_run(spec, a.only);
  }
  if (a.srun && !a.o_only->count())
    throw std::invalid_argument("--srun starts one run's workers in its Slurm job: give the run with --only");
  if (a.slurm) return submit_to_slurm(spec, a);
  SrunLaunch launch;
  if (a.srun) launch = srun_launch();
  if (a.dry_run) {
    check_dir_creatable(spec.out);  // what a real run would refuse, a dry run refuses
    for (const SweepRun& r : spec.runs) std::printf("%s\t%s\n", r.id.c_str(), r.config.dump().c_str());
    return 0;
  }
  // One sweep at a time in a folder; an array task (--only) leaves the lock
  // to its run's training, so the tasks of one job run side by side.
  check_sweep_fits_memory(spec);
  std::optional<FolderLock> lock;
  if (!a.o_only->count()) {
    ensure_writable_dir(spec.out);
    lock.emplace(spec.out);
  }
  const SweepOutcome o = run_sweep(spec, fs::read_symlink("/proc/self/exe"), a.srun ? &launch : nullptr);
  std::printf("sweep %s: %d runs done, %d finished before, %d failed%s; runs in %s\n", spec.name.c_str(), o.done,
              o.skipped, o.failed, o.interrupted ? ", interrupted (rerun to resume)" : "", spec.out.c_str());
  if (o.interrupted) return 130;
  return o.failed ? 1 : 0;
}

void run_report_command(const ReportArgs& a) {
  const auto runs = collect_runs(a.dir);
  ReportOptions opts;
  opts.out = a.out.empty() ? fs::path(a.dir) : fs::path(a.out);
  opts.name = a.name;
  opts.reference = a.reference;
  opts.plots = !a.no_plots;
  opts.videos_from = a.dir;
  if (!(a.sr_mark > 0 && a.sr_mark <= 1)) throw std::invalid_argument("--sr-mark must be in (0, 1]");
  opts.sr_mark = a.sr_mark;
  opts.runs_dir = a.dir;
  opts.command = report_command_text(a);
  const ReportFiles f = write_report(runs, opts);
  std::printf("%zu runs -> %s, %s, %s", runs.size(), f.markdown.c_str(), f.html.c_str(), f.csv.c_str());
  for (const auto& p : f.plots) std::printf(", %s", p.c_str());
  std::printf("\n");
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* c = app.add_subcommand("sweep", "Run a grid of training runs in parallel processes (resumable)");
  c->add_option("file", a->file, "Sweep file (JSON, see docs/file-formats.md)")->required();
  c->add_option("--out", a->out, "Folder of the runs (default: the file's \"out\")");
  add_number_option(c, "--jobs", &a->jobs, 1, kMaxThreads, "Runs at once (default: the file's, else one per core)");
  c->add_flag("--dry-run", a->dry_run, "Print each run and its config, run nothing (with --slurm: write the job script, submit nothing)");
  c->add_flag("--slurm", a->slurm, "Submit the unfinished runs as a Slurm job array (sbatch; settings from the file's \"slurm\")");
  a->o_only = c->add_option("--only", a->only, "Run only the run with this id (<setting>/<model>/seed<k>), as each array task does");
  c->add_flag("--srun", a->srun,
              "With --only, inside a Slurm job: train the run's DD-PPO workers as one srun step, a task each (what "
              "the --slurm job script does)");
  c->callback([a] {
    const int rc = run_sweep_command(*a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_report_command(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* c = app.add_subcommand("report", "Summarise a sweep: summary.csv, a Markdown table, SR plots");
  c->add_option("dir", a->dir, "Sweep folder")->required();
  c->add_option("--out", a->out, "Where to write (default: the sweep folder)");
  c->add_option("--name", a->name, "Name of the Markdown file");
  c->add_option("--reference", a->reference, "JSON of published numbers to show beside ours");
  c->add_flag("--no-plots", a->no_plots, "Skip the gnuplot pictures");
  add_number_option(c, "--sr-mark", &a->sr_mark, "Training SR whose first crossing the tables report (default 0.9)");
  c->callback([a] { run_report_command(*a); });
}

}  // namespace relnav::cli
