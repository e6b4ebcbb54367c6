// The sweep file: a grid of training runs (settings x models x seeds), read
// and checked into a SweepSpec before anything starts.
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
  bool eval_snapshots = false;  // the sweep's eval.snapshots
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
  bool eval_sample = false;  // eval.policy "sample": `relnav eval --sample`
  // Also evaluate each snapshot (snapshots/step_N.pt) into evals/step_N.json:
  // eval SR against training time.
  bool eval_snapshots = false;
  std::vector<SweepRun> runs;
};

// Reads and checks a sweep file (format in docs/file-formats.md, "Sweep files"): every run's config is
// validated here, so a bad key fails before anything starts. `out_override`,
// when not empty, replaces the file's "out". Relative paths in the file are
// relative to the file's folder. Throws std::invalid_argument naming the file
// and the field.
SweepSpec load_sweep(const std::filesystem::path& file, const std::filesystem::path& out_override);

// A run is finished when its eval.json exists, its run.json is the config
// the spec gives now and, with eval.snapshots, every snapshot is evaluated.
bool run_finished(const SweepRun& run);

// The run's snapshots (snapshots/step_N.pt) without an evals/step_N.json, by
// N, leaving out the one at the run's last logged step (the final
// checkpoint's weights, which eval.json evaluates). Empty unless
// run.eval_snapshots.
std::vector<std::filesystem::path> unevaluated_snapshots(const SweepRun& run);

// Roughly the bytes one worker of the run holds (TrainConfig::memory_estimate).
double run_memory_estimate(const SweepRun& run);

// Env steps the run in `dir` has logged so far (metrics.csv's last row); 0
// before its first row.
int64_t last_logged_steps(const std::filesystem::path& dir);

// The run.json the run's folder holds, or "" when it has none.
std::string recorded_config(const SweepRun& run);

// Whether `recorded` (a run.json's text, "" when none) describes what `run`
// trains: the same config once each side's absent keys take their defaults,
// so that a key relnav gained since, at its default, leaves a run current.
bool records_run(const SweepRun& run, const std::string& recorded);
// run_finished, given the run.json read before (recorded_config).
bool finished_with(const SweepRun& run, const std::string& recorded);

// `spec` cut down to the run named `id`; std::invalid_argument when none is.
SweepSpec only_run(const SweepSpec& spec, const std::string& id);

}  // namespace relnav::experiments
