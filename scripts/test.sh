#!/usr/bin/env bash
# The whole test suite: set up, build Release and run every test, then build
# with ASan+UBSan (-DRELNAV_SANITIZE=ON) and run it again. --fast skips the
# sanitizer pass.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs="$(nproc)"

# slurmctld, slurmd, slurm-client, munge: the tests that start a Slurm of one
# or two nodes on this host for `relnav sweep --slurm` (they skip themselves
# without them).
export RELNAV_EXTRA_PACKAGES="slurmctld slurmd slurm-client munge"
scripts/setup.sh build
ctest --test-dir build --output-on-failure -j"$jobs"

# The sanitizer pass leaves out what it adds nothing to and what costs most
# under it: the command-line bad-input loops, which start the binary hundreds
# of times (their parsing runs in process, under the sanitizers, in
# relnav_cli_fuzz_tests), the stop-and-resume of `train --nproc` through the
# binary (the same path runs under it in process in test_distributed.cpp), the
# sweeps on a real Slurm (the same sweep, job-script and srun code runs under
# it with the stand-in sbatch and srun), and the tests that train until a
# model learns (the same training code runs under it in the shorter trainer
# tests). All of them run in the Release pass.
sanitizer_skip='^(Cli\.NumbersAreParsedWhole_InRange_NeverWrapped'
sanitizer_skip+='|Cli\.TrainAndEvalRefuseBadInputInOneLine|Cli\.BadInputIsOneLineErrorAndWritesNothing'
sanitizer_skip+='|Cli\.BadModelKeysFailBeforeTheRunFolderExists|Cli3D\.Env3DBadInputIsAOneLineErrorAndWritesNothing'
sanitizer_skip+='|Cli3D\.Scene3DBadFlagsAreOneLineErrorsAndWriteNothing|Cli3D\.EvalScriptedBadInputIsAOneLineError'
sanitizer_skip+='|CliTest\.RecordRefusesBadInputInOneLine|CliTest\.Record3DRefusesBadFlagsInOneLineAndWritesNothing'
sanitizer_skip+='|DistributedCli\.BadLaunchesAreOneLineErrorsAndWriteNothing|SlurmSweep\.BadSettingsAndLaunchesAreOneLineErrors'
sanitizer_skip+='|DistributedCli\.SigtermStopsEveryWorkerAtOneUpdateAndTheRunResumes'
sanitizer_skip+='|SlurmSweep\.ARealSingleNodeSlurmRunsTheSweepAndResumesARunStoppedBeforeItsLimit'
sanitizer_skip+='|SlurmSweep\.ARealTwoNodeSlurmTrainsADdPpoRunWithAWorkerOnEachNodeAndResumesItAfterSigterm'
sanitizer_skip+='|TrainerTest\.TinyTrainingRunLearnsTheTask|Memory\.GruCarriesInformationAcrossStepsWhereAMemorylessModelCannot)$'

if [ "${1:-}" != "--fast" ]; then
  scripts/setup.sh build-sanitize -DRELNAV_SANITIZE=ON -DRELNAV_BUILD_BENCH=OFF
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -E "$sanitizer_skip"
fi
