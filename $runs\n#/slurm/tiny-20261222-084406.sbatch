#!/bin/bash
# relnav sweep tiny: one array task per unfinished run (listed in tiny-20261222-084406.runs); each trains (resuming from its checkpoint) and evaluates its run.
#SBATCH --job-name="relnav-tiny"
#SBATCH --array=0-1
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --output="/work/main/$runs\\n#/slurm/tiny-20261222-084406-%a.log"
set -euo pipefail
id=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" '/work/main/$runs\n#/slurm/tiny-20261222-084406.runs')
exec '/work/main/build/relnav' sweep '/tmp/relnav-test-7722-SlurmSweep-BadSettingsAndLaunchesAreOneLineErrors/grid.json' --out '/work/main/$runs\n#' --only "$id"
