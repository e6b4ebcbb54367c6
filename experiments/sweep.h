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

struct SweepSpec {
  std::string name;
  std::filesystem::path out;
  int jobs = 0;             // runs at once; 0 = one per core
  int threads_per_run = 1;  // LibTorch threads of each run; 0 = all cores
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

struct SweepOutcome {
  int done = 0, skipped = 0, failed = 0;
  bool interrupted = false;
};

// Runs what is not finished yet: a run is finished when its eval.json exists
// and its run.json equals the one the spec gives now; anything else starts
// again. A failed run is reported with the end of its log and the others go
// on. SIGINT or SIGTERM stops starting runs, passes the signal on to the
// running ones and waits for them.
SweepOutcome run_sweep(const SweepSpec& spec, const std::filesystem::path& relnav_exe);

}  // namespace relnav::experiments
