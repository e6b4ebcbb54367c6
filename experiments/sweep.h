// relnav sweep: a grid of training runs (settings x models x seeds), each a
// child process in its own folder, at most `jobs` at a time, then evaluated.
// The sweep file is sweep_file.h, its Slurm job scripts slurm_script.h; this
// is the local runner.
#pragma once

#include <filesystem>

#include "experiments/slurm_script.h"
#include "experiments/sweep_file.h"

namespace relnav::experiments {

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
