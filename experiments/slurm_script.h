// A sweep on Slurm: the sbatch job-array script of its unfinished runs, and
// the srun step that starts a run's DD-PPO workers inside such a job.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/sweep_file.h"

namespace relnav::experiments {

// `s` inside single quotes, for a bash command line.
std::string shell_quoted(const std::string& s);

// `s` as one value of an #SBATCH line, which sbatch splits at spaces and cuts
// at an unquoted '#': inside double quotes, '"' and '\' escaped by '\'.
// Control characters cannot be represented: callers refuse them first.
std::string sbatch_quoted(const std::string& s);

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
// covers. Throws std::invalid_argument for a name or path holding a control
// character, std::runtime_error for I/O.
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

}  // namespace relnav::experiments
