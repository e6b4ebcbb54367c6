// relnav sweep --slurm: the job-array script, its submission, and its array
// tasks run by a stand-in sbatch (and by a real single-node Slurm where one
// is installed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

class SlurmSweep : public CliTest {
 protected:
  fs::path write_sweep(const std::string& slurm) {
    const fs::path f = dir_ / "grid.json";
    write_file_atomic(f, "{\"name\": \"tiny\", \"out\": \"runs\", \"jobs\": 1, " + slurm +
                             " \"eval\": {\"episodes\": 20, \"seed\": 1},"
                             " \"common\": {\"steps\": 64, \"num_envs\": 8},"
                             " \"settings\": {\"plain\": {\"distractors\": \"0:3\"}},"
                             " \"models\": [\"sg_td\"], \"seeds\": [1, 2]}");
    return f;
  }
  // The path the command printed after "script " (or "job script ").
  static fs::path script_of(const std::string& out) {
    const size_t at = out.find("script ");
    if (at == std::string::npos) return {};
    const size_t end = out.find_first_of(" \n", at + 7);
    return out.substr(at + 7, end - at - 7);
  }
  // An sbatch that runs each array task of the script in turn, here.
  fs::path fake_sbatch() {
    const fs::path bin = dir_ / "bin";
    fs::create_directories(bin);
    write_file_atomic(bin / "sbatch",
                      "#!/bin/bash\n"
                      "script=\"${@: -1}\"\n"
                      "range=$(sed -n 's/^#SBATCH --array=//p' \"$script\")\n"
                      "for i in $(seq \"${range%-*}\" \"${range#*-}\"); do\n"
                      "  SLURM_ARRAY_JOB_ID=4242 SLURM_ARRAY_TASK_ID=$i bash \"$script\" "
                      ">\"${script%.sbatch}-fake-$i.log\" 2>&1 || { echo \"task $i failed\"; exit 1; }\n"
                      "done\n"
                      "echo 4242\n");
    fs::permissions(bin / "sbatch", fs::perms::owner_all);
    return bin;
  }
  fs::path runs() const { return dir_ / "runs" / "plain" / "sg_td"; }
};

TEST_F(SlurmSweep, DryRunWritesAnArrayScriptOfTheUnfinishedRuns) {
  const fs::path f = write_sweep(
      "\"threads_per_run\": 2, \"slurm\": {\"time\": \"00:30:00\", \"partition\": \"debug\", \"mem\": \"2G\"},");
  const CliResult r = run("sweep " + f.string() + " --slurm --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("sweep tiny: 2 unfinished runs; job script "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(not submitted)"), std::string::npos) << r.out;
  const fs::path script = script_of(r.out);
  const std::string s = read_file(script);
  for (const char* line : {"#!/bin/bash\n", "#SBATCH --array=0-1\n", "#SBATCH --cpus-per-task=2\n",
                           "#SBATCH --time=00:30:00\n", "#SBATCH --partition=debug\n", "#SBATCH --mem=2G\n",
                           " --only \"$id\"\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  EXPECT_EQ(s.find("--account"), std::string::npos);
  fs::path runs_file = script;
  runs_file.replace_extension(".runs");
  EXPECT_EQ(read_file(runs_file), "plain/sg_td/seed1\nplain/sg_td/seed2\n");
  EXPECT_FALSE(fs::exists(runs()));  // nothing trained
}

TEST_F(SlurmSweep, BadSettingsAndLaunchesAreOneLineErrors) {
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"nodes\": 2},").string() + " --slurm --dry-run"),
                        "unknown field 'slurm.nodes'");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"time\": \"4 hours\"},").string() + " --slurm --dry-run"),
                        "slurm.time '4 hours' is not a Slurm time");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"mem\": \"2G\\n#SBATCH --x\"},").string() + " --slurm --dry-run"),
                        "slurm.mem");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"cpus_per_task\": -1},").string() + " --slurm"),
                        "slurm.cpus_per_task must be an integer");
  expect_one_line_error(run("sweep " + write_sweep("\"workers_per_run\": 0,").string()), "workers_per_run");
  const fs::path f = write_sweep("");
  fs::create_directories(dir_ / "empty");
  expect_one_line_error(run("sweep " + f.string() + " --slurm", "PATH=" + (dir_ / "empty").string() + " "),
                        "sbatch is not on the PATH");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed9"), "has no run 'plain/sg_td/seed9'");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed1 --slurm --dry-run"), "--only");
  EXPECT_FALSE(fs::exists(dir_ / "runs"));
}

// The array tasks keep a local sweep's layout: `relnav sweep` afterwards
// finds every run finished, and a resubmission covers only what is not.
TEST_F(SlurmSweep, ArrayTasksRunTheSweepAndOnlyUnfinishedRunsAreResubmitted) {
  const fs::path f = write_sweep("");
  const std::string path = "PATH=" + fake_sbatch().string() + ":$PATH ";
  CliResult r = run("sweep " + f.string() + " --slurm", path);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("submitted Slurm job 4242, 2 array tasks"), std::string::npos) << r.out;
  for (const char* seed : {"seed1", "seed2"}) EXPECT_TRUE(fs::exists(runs() / seed / "eval.json")) << seed;

  r = run("sweep " + f.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("0 runs done, 2 finished before"), std::string::npos) << r.out;

  fs::remove(runs() / "seed2" / "eval.json");
  r = run("sweep " + f.string() + " --slurm --dry-run");
  EXPECT_NE(r.out.find("1 unfinished runs"), std::string::npos) << r.out;
  r = run("sweep " + f.string() + " --slurm", path);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("1 array tasks"), std::string::npos) << r.out;
  fs::path runs_file = script_of(r.out);
  runs_file.replace_extension(".runs");
  EXPECT_EQ(read_file(runs_file), "plain/sg_td/seed2\n");
  EXPECT_TRUE(fs::exists(runs() / "seed2" / "eval.json"));
  r = run("sweep " + f.string() + " --slurm", path);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("every run is finished; nothing to submit"), std::string::npos) << r.out;
  r = run("report " + (dir_ / "runs").string() + " --no-plots");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 runs"), std::string::npos) << r.out;
}

// A real single-node Slurm on this host: munged, slurmctld and slurmd started
// by the test with a minimal slurm.conf (tests/cli/slurm_localhost.sh), a
// tiny sweep submitted with sbatch, waited for, checked, the daemons stopped.
TEST_F(SlurmSweep, ARealSingleNodeSlurmRunsTheSweep) {
  for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "squeue"}) {
    const std::string probe = std::string("command -v ") + tool + " >/dev/null 2>&1 || [ -x /usr/sbin/" + tool + " ]";
    if (std::system(probe.c_str()) != 0)
      GTEST_SKIP() << tool << " is not installed (Debian slurm-wlm and munge); the stand-in sbatch test covers the "
                   << "script, not Slurm itself";
  }
  if (::geteuid() != 0) GTEST_SKIP() << "starting slurmd needs root";
  const fs::path f = write_sweep("\"slurm\": {\"time\": \"00:10:00\"},");
  const std::string cmd = std::string("bash ") + RELNAV_SOURCE_DIR + "/tests/cli/slurm_localhost.sh " +
                          (dir_ / "slurm").string() + " " + RELNAV_BIN + " " + f.string() + " >" +
                          (dir_ / "slurm.log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log = read_file(dir_ / "slurm.log");
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) GTEST_SKIP() << "Slurm did not start here: " << log;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_NE(log.find("submitted Slurm job "), std::string::npos) << log;
  for (const char* seed : {"seed1", "seed2"}) EXPECT_TRUE(fs::exists(runs() / seed / "eval.json")) << seed << "\n" << log;
  const CliResult r = run("sweep " + f.string());
  EXPECT_NE(r.out.find("2 finished before"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace relnav
