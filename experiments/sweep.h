// relnav sweep: a grid of training runs (settings x models x seeds), each a
// child process in its own folder, at most `jobs` at a time, then evaluated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace relnav::experiments {

struct SweepRun {
  std::string id;          // "<setting>/<model>/seed<k>", also its folder under the sweep's out
  std::string setting, model;
  uint64_t seed = 0;
  std::filesystem::path dir;
  nlohmann::json config;   // config keys for `relnav train --config`
  int64_t steps = 0;
};

// How a sweep asks Slurm for each run's resources (the sweep file's "slurm").
struct SlurmSpec {
  int nodes = 1;                   // a run's DD-PPO workers spread over this many nodes
  int cpus_per_task = 0;           // per worker (Slurm task); 0: threads_per_run
  std::string time = "04:00:00";   // --time
  int stop_before_limit_s = 120;   // SIGTERM this long before the time limit: a checkpoint, then a clean stop; 0: none
  std::string partition, account, mem;  // optional, left out when empty
};

struct SweepSpec {
  std::string name;
  std::filesystem::path out;
  int jobs = 0;             // runs at once; 0 = one per core
  int threads_per_run = 1;  // LibTorch threads of each run (each worker's); 0 = all cores
  int workers_per_run = 1;  // DD-PPO workers of each run (`train --nproc`)
  SlurmSpec slurm;
  int64_t eval_episodes = 1000;
  int64_t eval_seed = 0;
  std::vector<SweepRun> runs;
};

// Reads and checks a sweep file (format in the README): every run's config is
// validated here, so a bad key fails before anything starts. `out_override`,
// when not empty, replaces the file's "out". Relative paths in the file are
// relative to the file's folder. Throws std::invalid_argument naming the file
// and the field.
SweepSpec load_sweep(const std::filesystem::path& file, const std::filesystem::path& out_override);

// A run is finished when its eval.json exists and its run.json is the config
// the spec gives now.
bool run_finished(const SweepRun& run);

// `s` inside single quotes, for a bash command line.
std::string shell_quoted(const std::string& s);

// `spec` cut down to the run named `id`; std::invalid_argument when none is.
SweepSpec only_run(const SweepSpec& spec, const std::string& id);

struct SlurmJob {
  std::filesystem::path script, runs_file;  // empty when every run is finished
  int runs = 0;
};

// An sbatch job-array script, one array task per unfinished run, each of
// which runs `relnav sweep FILE --out OUT --only ID` (train, resuming from
// the checkpoint if there is one, then evaluate), so the folder layout, the
// reports and later local reruns are those of a local sweep. A run of several
// DD-PPO workers is a job of `nodes` x workers_per_run / nodes tasks whose
// training is one srun step (--srun). Written under
// OUT/slurm/ with a time stamp in its name, beside the list of the runs it
// covers. Throws std::runtime_error for I/O.
SlurmJob write_slurm_job(const SweepSpec& spec, const std::filesystem::path& sweep_file,
                         const std::filesystem::path& relnav_exe);

// How `relnav sweep --only ID --srun` starts a run's DD-PPO workers inside
// the Slurm job it runs in: one srun task per worker, rank 0 on this host.
struct SrunLaunch {
  std::string srun;         // the srun executable
  std::string master_addr;  // this host, where the batch script and rank 0 run
  int master_port = 0;
};

// The srun command line that runs `train_argv` (`relnav train ...`) as the
// spec's workers, each given torchrun's variables from its Slurm task.
std::vector<std::string> srun_train_command(const SweepSpec& spec, const SrunLaunch& launch,
                                            const std::vector<std::string>& train_argv);

struct SweepOutcome {
  int done = 0, skipped = 0, failed = 0;
  bool interrupted = false;
};

// Runs what is not finished yet: a run is finished when its eval.json exists
// and its run.json equals the one the spec gives now; anything else starts
// again. A failed run is reported with the end of its log and the others go
// on. SIGINT or SIGTERM stops starting runs, passes the signal on to the
// running ones and waits for them. With `srun`, training runs as an srun
// step (srun_train_command) instead of `train --nproc`.
SweepOutcome run_sweep(const SweepSpec& spec, const std::filesystem::path& relnav_exe,
                       const SrunLaunch* srun = nullptr);

}  // namespace relnav::experiments
