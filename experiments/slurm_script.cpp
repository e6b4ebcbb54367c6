#include "experiments/slurm_script.h"

#include <algorithm>
#include <ctime>
#include <stdexcept>

#include "sim/base/file_io.h"
#include "sim/base/printable.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

namespace {

// `s` for a filename pattern of sbatch (--output), which expands %a, %j...:
// each '%' doubled, so that the path is taken as it is.
std::string slurm_pattern_literal(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

// What the script holds must not break out of its line or its quotes.
void check_script_text(const std::string& what, const std::string& text) {
  if (has_control_character(text))
    throw std::invalid_argument(what + " '" + printable(text) +
                                "' holds a control character (a line break, tab or NUL): it cannot go into a job script");
}

int cpus_per_worker(const SweepSpec& spec) {
  return spec.slurm.cpus_per_task > 0 ? spec.slurm.cpus_per_task : std::max(1, spec.threads_per_run);
}

// The #SBATCH lines of the job's resources: nodes, tasks, CPUs, time, the
// stop signal and the optional partition, account and memory.
std::string sbatch_resources(const SweepSpec& spec) {
  const bool dd_ppo = spec.workers_per_run > 1;
  std::string s;
  if (dd_ppo)
    s += "#SBATCH --nodes=" + std::to_string(spec.slurm.nodes) + "\n#SBATCH --ntasks-per-node=" +
         std::to_string(spec.workers_per_run / spec.slurm.nodes) + "\n";
  else
    s += "#SBATCH --nodes=1\n#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(cpus_per_worker(spec)) + "\n";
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
  return s;
}

// The whole script of `job`, whose files are named `base` in `dir`.
std::string slurm_script_text(const SweepSpec& spec, const SlurmJob& job, const fs::path& dir, const std::string& base,
                              const fs::path& sweep_file, const fs::path& relnav_exe) {
  const bool dd_ppo = spec.workers_per_run > 1;
  std::string s = "#!/bin/bash\n";
  s += "# relnav sweep " + spec.name + ": one array task per unfinished run (listed in " + job.runs_file.filename().string() +
       "); each trains (resuming from its checkpoint) and evaluates its run.\n";
  s += "#SBATCH --job-name=" + sbatch_quoted("relnav-" + spec.name) + "\n";
  s += "#SBATCH --array=0-" + std::to_string(job.runs - 1) + "\n";
  s += sbatch_resources(spec);
  s += "#SBATCH --output=" + sbatch_quoted(slurm_pattern_literal((dir / base).string()) + "-%a.log") + "\n";
  s += "set -euo pipefail\n";
  s += "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " + shell_quoted(job.runs_file) + ")\n";
  s += "exec " + shell_quoted(fs::absolute(relnav_exe)) + " sweep " + shell_quoted(fs::absolute(sweep_file)) +
       " --out " + shell_quoted(fs::absolute(spec.out)) + " --only \"$id\"" + (dd_ppo ? " --srun" : "") + "\n";
  return s;
}

}  // namespace

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string sbatch_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

SlurmJob write_slurm_job(const SweepSpec& spec, const fs::path& sweep_file, const fs::path& relnav_exe) {
  SlurmJob job;
  std::string ids;
  for (const SweepRun& r : spec.runs)
    if (!run_finished(r)) {
      ids += r.id + "\n";
      ++job.runs;
    }
  if (job.runs == 0) return job;
  check_script_text("sweep name", spec.name);
  check_script_text("out folder", fs::absolute(spec.out).string());
  check_script_text("sweep file", fs::absolute(sweep_file).string());
  check_script_text("relnav executable", fs::absolute(relnav_exe).string());
  ensure_writable_dir(spec.out / "slurm");
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&now));
  const fs::path dir = fs::absolute(spec.out / "slurm");
  const std::string base = spec.name + "-" + stamp;
  job.runs_file = dir / (base + ".runs");
  job.script = dir / (base + ".sbatch");
  const std::string script = slurm_script_text(spec, job, dir, base, sweep_file, relnav_exe);
  write_file_atomic(job.runs_file, ids);
  write_file_atomic(job.script, script);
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

}  // namespace relnav::experiments
