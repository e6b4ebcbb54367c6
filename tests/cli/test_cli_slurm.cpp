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
  fs::path write_sweep(const std::string& slurm, const std::string& seeds = "[1, 2]",
                       const std::string& common = "{\"steps\": 64, \"num_envs\": 8}") {
    const fs::path f = dir_ / "grid.json";
    write_file_atomic(f, "{\"name\": \"tiny\", \"out\": \"runs\", \"jobs\": 1, " + slurm +
                             " \"eval\": {\"episodes\": 20, \"seed\": 1},"
                             " \"common\": " + common + ","
                             " \"settings\": {\"plain\": {\"distractors\": \"0:3\"}},"
                             " \"models\": [\"sg_td\"], \"seeds\": " + seeds + "}");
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
                      "  SLURM_JOB_ID=$((4242 + i)) SLURM_ARRAY_JOB_ID=4242 SLURM_ARRAY_TASK_ID=$i bash \"$script\" "
                      ">\"${script%.sbatch}-fake-$i.log\" 2>&1 || { echo \"task $i failed\"; exit 1; }\n"
                      "done\n"
                      "echo 4242\n");
    fs::permissions(bin / "sbatch", fs::perms::owner_all);
    return bin;
  }
  // An srun that notes its command line and starts --ntasks copies of the
  // command here, each with its task's SLURM_PROCID and SLURM_LOCALID.
  void fake_srun(const fs::path& bin) {
    write_file_atomic(bin / "srun",
                      "#!/bin/bash\n"
                      "echo \"$*\" >>\"$(dirname \"$0\")/srun.calls\"\n"
                      "n=1 per=1\n"
                      "while [[ $1 == --* ]]; do\n"
                      "  case $1 in --ntasks=*) n=${1#*=} ;; --ntasks-per-node=*) per=${1#*=} ;; esac\n"
                      "  shift\n"
                      "done\n"
                      "pids=()\n"
                      "for ((i = 0; i < n; i++)); do SLURM_PROCID=$i SLURM_LOCALID=$((i % per)) \"$@\" & pids+=($!); done\n"
                      "rc=0\n"
                      "for p in \"${pids[@]}\"; do wait \"$p\" || rc=1; done\n"
                      "exit $rc\n");
    fs::permissions(bin / "srun", fs::perms::owner_all);
  }
  // The "weights digest: ..." line a training log ends with.
  static std::string digest_in(const fs::path& log) {
    const std::string s = read_file(log);
    const size_t at = s.rfind("weights digest: ");
    return at == std::string::npos ? "" : s.substr(at, s.find('\n', at) - at);
  }
  fs::path runs() const { return dir_ / "runs" / "plain" / "sg_td"; }
  // The array tasks' logs, one after the other.
  std::string job_logs() const {
    std::string all;
    for (const auto& e : fs::directory_iterator(dir_ / "runs" / "slurm"))
      if (e.path().extension() == ".log") all += read_file(e.path());
    return all;
  }
  static size_t rows_of(const fs::path& csv) {
    const std::string s = read_file(csv);
    return static_cast<size_t>(std::count(s.begin(), s.end(), '\n'));
  }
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
                           "#SBATCH --nodes=1\n#SBATCH --ntasks=1\n", "#SBATCH --signal=B:TERM@120\n",
                           " --only \"$id\"\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  EXPECT_EQ(s.find("--account"), std::string::npos);
  fs::path runs_file = script;
  runs_file.replace_extension(".runs");
  EXPECT_EQ(read_file(runs_file), "plain/sg_td/seed1\nplain/sg_td/seed2\n");
  EXPECT_FALSE(fs::exists(runs()));  // nothing trained
}

// A run of 4 DD-PPO workers on 2 nodes: 2 tasks per node of 1 CPU each, and
// training as one srun step.
TEST_F(SlurmSweep, ADdPpoRunIsAJobOfNodesTimesTasksPerNode) {
  const fs::path f = write_sweep("\"workers_per_run\": 4, \"slurm\": {\"nodes\": 2, \"stop_before_limit_s\": 300},");
  const CliResult r = run("sweep " + f.string() + " --slurm --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s = read_file(script_of(r.out));
  for (const char* line : {"#SBATCH --nodes=2\n#SBATCH --ntasks-per-node=2\n", "#SBATCH --cpus-per-task=1\n",
                           "#SBATCH --signal=TERM@300\n",
                           " --only \"$id\" --srun\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  EXPECT_EQ(s.find("--ntasks=1"), std::string::npos) << s;
}

// The array task of a 2-worker run trains through srun (a stand-in that
// starts both tasks here) and ends with the weights of the same run trained
// locally by `train --nproc 2`.
TEST_F(SlurmSweep, ASrunStepTrainsTheWeightsOfALocalNprocRun) {
  const fs::path f = write_sweep("\"workers_per_run\": 2, \"slurm\": {\"nodes\": 2},", "[1]");
  const fs::path bin = fake_sbatch();
  fake_srun(bin);
  CliResult r = run("sweep " + f.string() + " --slurm", "PATH=" + bin.string() + ":$PATH ");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  ASSERT_TRUE(fs::exists(runs() / "seed1" / "eval.json")) << read_file(runs() / "seed1" / "log.txt");
  const std::string calls = read_file(bin / "srun.calls");
  EXPECT_EQ(std::count(calls.begin(), calls.end(), '\n'), 1) << calls;
  EXPECT_EQ(calls.rfind("--kill-on-bad-exit=1 --nodes=2 --ntasks=2 --ntasks-per-node=1 --cpus-per-task=1 bash -c ", 0), 0u)
      << calls;
  EXPECT_NE(calls.find(" train --config "), std::string::npos) << calls;
  EXPECT_EQ(calls.find("--nproc"), std::string::npos) << calls;
  const std::string slurm_digest = digest_in(runs() / "seed1" / "log.txt");
  ASSERT_FALSE(slurm_digest.empty()) << read_file(runs() / "seed1" / "log.txt");
  EXPECT_NE(read_file(runs() / "seed1" / "log.txt").find("on 2 workers"), std::string::npos);

  r = run("sweep " + f.string() + " --out " + (dir_ / "local").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(digest_in(dir_ / "local" / "plain" / "sg_td" / "seed1" / "log.txt"), slurm_digest);
}

TEST_F(SlurmSweep, BadSettingsAndLaunchesAreOneLineErrors) {
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"gpus\": 2},").string() + " --slurm --dry-run"),
                        "unknown field 'slurm.gpus'");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"nodes\": 0},").string() + " --slurm --dry-run"),
                        "slurm.nodes must be an integer");
  expect_one_line_error(
      run("sweep " + write_sweep("\"workers_per_run\": 3, \"slurm\": {\"nodes\": 2},").string() + " --slurm --dry-run"),
      "slurm.nodes (2) must divide workers_per_run (3)");
  expect_one_line_error(
      run("sweep " + write_sweep("\"slurm\": {\"stop_before_limit_s\": 1e9},").string() + " --slurm --dry-run"),
      "slurm.stop_before_limit_s");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"time\": \"4 hours\"},").string() + " --slurm --dry-run"),
                        "slurm.time '4 hours' is not a Slurm time");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"mem\": \"2G\\n#SBATCH --x\"},").string() + " --slurm --dry-run"),
                        "slurm.mem");
  expect_one_line_error(run("sweep " + write_sweep("\"slurm\": {\"cpus_per_task\": -1},").string() + " --slurm"),
                        "slurm.cpus_per_task must be an integer");
  expect_one_line_error(run("sweep " + write_sweep("\"workers_per_run\": 0,").string()), "workers_per_run");
  // What reaches a job script: a line break in a path, a name that is not a file name.
  for (const auto& [field, needle] :
       std::vector<std::pair<std::string, std::string>>{{"\"out\": \"runs\\ntouch PWNED\\n#\",", "holds a control character"},
                                                        {"\"name\": \"../x\",", "sweep name '../x' may hold only"},
                                                        {"\"name\": \"\",", "sweep name '' is not a folder name"}}) {
    std::string text = read_file(write_sweep(""));
    text.replace(text.find("\"name\": \"tiny\", \"out\": \"runs\","), 30, field);
    if (field.rfind("\"out\"", 0) != 0) text.insert(1, "\"out\": \"runs\", ");
    const fs::path g = dir_ / "hostile.json";
    write_file_atomic(g, text);
    expect_one_line_error(run("sweep " + g.string() + " --slurm --dry-run"), needle);
  }
  expect_one_line_error(run("sweep " + write_sweep("").string() + " --slurm --dry-run --out \"$(printf 'runs\\n#')\""),
                        "holds a control character");
  EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  const fs::path f = write_sweep("");
  fs::create_directories(dir_ / "empty");
  expect_one_line_error(run("sweep " + f.string() + " --slurm", "PATH=" + (dir_ / "empty").string() + " "),
                        "sbatch is not on the PATH");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed9"), "has no run 'plain/sg_td/seed9'");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed1 --slurm --dry-run"), "--only");
  expect_one_line_error(run("sweep " + f.string() + " --srun"), "give the run with --only");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed1 --srun", "env -u SLURM_JOB_ID "),
                        "--srun: not inside a Slurm job");
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed1 --srun",
                            "SLURM_JOB_ID=7 PATH=" + (dir_ / "empty").string() + " "),
                        "srun is not on the PATH");
  const fs::path bin = fake_sbatch();
  fake_srun(bin);
  expect_one_line_error(run("sweep " + f.string() + " --only plain/sg_td/seed1 --srun",
                            "SLURM_JOB_ID=7 MASTER_PORT=http PATH=" + bin.string() + " "),
                        "MASTER_PORT='http'");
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

// Why a Slurm cluster cannot be started on this host for a test, or "".
std::string why_no_local_slurm() {
  for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "srun"}) {
    const std::string probe = std::string("command -v ") + tool + " >/dev/null 2>&1 || [ -x /usr/sbin/" + tool + " ]";
    if (std::system(probe.c_str()) != 0)
      return std::string(tool) + " is not installed (Debian slurm-wlm and munge); the stand-in sbatch tests cover the "
                                 "script, not Slurm itself";
  }
  if (::geteuid() != 0) return "starting slurmd needs root";
  return "";
}

// scripts/slurm_localhost.sh: munged, slurmctld and `nodes` slurmd started
// by the test with a minimal slurm.conf, the sweep submitted with sbatch and
// waited for, the daemons stopped. The script's output goes to `log`; its
// exit status is returned (77: Slurm did not start).
int submit_to_local_slurm(const fs::path& dir, const fs::path& sweep, int nodes, std::string* log,
                          const std::string& stop_at = "") {
  const std::string cmd = std::string("bash ") + RELNAV_SOURCE_DIR + "/scripts/slurm_localhost.sh " +
                          (dir / "slurm").string() + " " + RELNAV_BIN + " " + sweep.string() + " " +
                          std::to_string(nodes) + " " + stop_at + " >" + (dir / "slurm.log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  *log = read_file(dir / "slurm.log");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Array tasks of single-worker runs; SIGTERM to the batch shells, as the
// time limit sends it (--signal=B:TERM@...), stops training with a
// checkpoint and the resubmitted run resumes from it.
TEST_F(SlurmSweep, ARealSingleNodeSlurmRunsTheSweepAndResumesARunStoppedBeforeItsLimit) {
  if (const std::string why = why_no_local_slurm(); !why.empty()) GTEST_SKIP() << why;
  // 1,000 updates: enough that the SIGTERM (its watcher polls every 0.1 s)
  // lands before the end on loaded cores too; 200 were once all done first.
  const fs::path f = write_sweep("\"slurm\": {\"time\": \"00:10:00\"},", "[1, 2]",
                                 "{\"steps\": 8000, \"num_envs\": 4, \"num_steps\": 2}");
  std::string log;
  const int code = submit_to_local_slurm(dir_, f, 1, &log, (runs() / "seed1" / "metrics.csv").string() + ":6");
  if (code == 77) GTEST_SKIP() << "Slurm did not start here: " << log;
  ASSERT_EQ(code, 0) << log;
  EXPECT_NE(log.find("submitted Slurm job "), std::string::npos) << log;
  for (const char* seed : {"seed1", "seed2"}) EXPECT_TRUE(fs::exists(runs() / seed / "eval.json")) << seed << "\n" << log;
  const size_t at = log.find("sent SIGTERM at ");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_LT(std::stoi(log.substr(at + 16)), 1001) << log;
  EXPECT_NE(job_logs().find("resuming from its checkpoint"), std::string::npos) << job_logs();
  EXPECT_EQ(rows_of(runs() / "seed1" / "metrics.csv"), 1001u);  // 1,000 updates, each logged once across the break
  const CliResult r = run("sweep " + f.string());
  EXPECT_NE(r.out.find("2 finished before"), std::string::npos) << r.out;
}

// A 2-worker DD-PPO run on two Slurm nodes (two slurmd on this host, one CPU
// each): the srun step puts a worker on each node; SIGTERM to the job, as its
// time limit sends it, stops both workers at one update with a checkpoint;
// the resubmitted run resumes, and ends with the weights of the same run
// trained locally by `train --nproc 2` without a break.
TEST_F(SlurmSweep, ARealTwoNodeSlurmTrainsADdPpoRunWithAWorkerOnEachNodeAndResumesItAfterSigterm) {
  if (const std::string why = why_no_local_slurm(); !why.empty()) GTEST_SKIP() << why;
  const fs::path f = write_sweep("\"workers_per_run\": 2, \"slurm\": {\"nodes\": 2, \"time\": \"00:10:00\"},", "[1]",
                                 "{\"steps\": 1600, \"num_envs\": 4, \"num_steps\": 2}");
  const fs::path run_dir = runs() / "seed1";
  std::string log;
  const int code = submit_to_local_slurm(dir_, f, 2, &log, (run_dir / "metrics.csv").string() + ":6");
  if (code == 77) GTEST_SKIP() << "Slurm did not start here: " << log;
  ASSERT_EQ(code, 0) << log;
  const std::string run_log = read_file(run_dir / "log.txt");
  ASSERT_TRUE(fs::exists(run_dir / "eval.json")) << log << run_log;
  EXPECT_NE(log.find("n1: 2 step task(s) launched"), std::string::npos) << log;  // one per submission
  EXPECT_NE(log.find("n2: 2 step task(s) launched"), std::string::npos) << log;
  const size_t at = log.find("sent SIGTERM at ");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_LT(std::stoi(log.substr(at + 16)), 101) << log;  // stopped before its 100 updates
  EXPECT_NE(job_logs().find("resuming from its checkpoint"), std::string::npos) << job_logs();
  EXPECT_NE(run_log.find("on 2 workers"), std::string::npos) << run_log;
  EXPECT_EQ(rows_of(run_dir / "metrics.csv"), 101u);  // each of the 100 updates logged once across the break
  const std::string slurm_digest = digest_in(run_dir / "log.txt");
  ASSERT_FALSE(slurm_digest.empty()) << run_log;
  const CliResult r = run("sweep " + f.string() + " --out " + (dir_ / "local").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(digest_in(dir_ / "local" / "plain" / "sg_td" / "seed1" / "log.txt"), slurm_digest);
}

}  // namespace
}  // namespace relnav
