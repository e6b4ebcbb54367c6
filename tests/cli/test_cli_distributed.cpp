// DD-PPO through the binary: `train --nproc N`, torchrun's environment
// convention, stopping, resuming and a worker that dies.
#include <fstream>
#include <string>
#include <vector>

#include "sim/base/local_port.h"
#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string env_steps_of_last_row(const fs::path& csv) {
  const auto rows = lines_of(csv);
  if (rows.size() < 2) return "";
  const std::string& last = rows.back();
  const size_t a = last.find(',');
  return last.substr(a + 1, last.find(',', a + 1) - a - 1);
}

class DistributedCli : public CliTest {
 protected:
  const std::string small = "--task 2d --model sg_td --distractors 0:3 num_envs=4 num_steps=2 threads=1";
};

TEST_F(DistributedCli, NprocTrainsOneRunAndResumesOnlyWithItsWorkerCount) {
  const fs::path out = dir_ / "run";
  const CliResult r = run("train --nproc 2 " + small + " --steps 64 checkpoint_every=0 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("for 64 env steps on 2 workers"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;  // rank 0 alone reports
  EXPECT_EQ(lines_of(out / "metrics.csv").size(), 5u);  // 4 updates of 2 x 4 x 2 steps
  EXPECT_EQ(env_steps_of_last_row(out / "metrics.csv"), "64");
  expect_one_line_error(run("train --resume --out " + out.string()),
                        "was trained by 2 worker(s), not 1; resume with --nproc 2");
  expect_one_line_error(run("train --resume --nproc 3 --out " + out.string()), "trained by 2 worker(s), not 3");
  const CliResult again = run("train --resume --nproc 2 --out " + out.string());
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(lines_of(out / "metrics.csv").size(), 5u);
}

TEST_F(DistributedCli, BadLaunchesAreOneLineErrorsAndWriteNothing) {
  const std::string out = (dir_ / "never").string();
  expect_one_line_error(run("train --nproc 2 " + small + " --out " + out, "RANK=0 WORLD_SIZE=2 "),
                        "--nproc starts its own workers");
  expect_one_line_error(run("train " + small + " --out " + out, "WORLD_SIZE=two RANK=0 "), "WORLD_SIZE='two'");
  expect_one_line_error(run("train " + small + " --out " + out, "WORLD_SIZE=2 "), "RANK is not");
  expect_one_line_error(run("train " + small + " --out " + out, "RANK=2 WORLD_SIZE=2 "), "RANK='2'");
  expect_one_line_error(run("train " + small + " --out " + out, "RANK=0 WORLD_SIZE=2 MASTER_PORT=0 "),
                        "MASTER_PORT='0'");
  expect_one_line_error(run("train --nproc 0 " + small + " --out " + out), "--nproc: '0'");
  expect_one_line_error(run("train --nproc 2 " + small + " lr=-1 --out " + out), "lr");
  EXPECT_FALSE(fs::exists(out));
}

// SIGTERM to the launcher reaches every worker: all stop at one update, with
// a checkpoint, and the resumed run finishes the steps.
TEST_F(DistributedCli, SigtermStopsEveryWorkerAtOneUpdateAndTheRunResumes) {
  const fs::path out = dir_ / "run";
  const std::string script =
      "(" + std::string(RELNAV_BIN) + " train --nproc 2 " + small + " --steps 1600 --out " + out.string() +
      " > " + (dir_ / "o").string() + " 2> " + (dir_ / "e").string() + " & pid=$!; " +
      "for i in $(seq 1200); do [ $(cat " + (out / "metrics.csv").string() +
      " 2>/dev/null | wc -l) -ge 4 ] && break; sleep 0.1; done; kill -TERM $pid; wait $pid; echo $? > " +
      (dir_ / "code").string() + ")";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(read_file(dir_ / "code"), "130\n") << read_file(dir_ / "e");
  EXPECT_NE(read_file(dir_ / "o").find("resume with: relnav train --resume --out"), std::string::npos);
  const size_t rows = lines_of(out / "metrics.csv").size();
  EXPECT_LT(rows, 101u);  // stopped before the end
  const CliResult r = run("train --resume --nproc 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines_of(out / "metrics.csv").size(), 101u);  // 100 updates of 16 steps, each logged once
  EXPECT_EQ(env_steps_of_last_row(out / "metrics.csv"), "1600");
}

// Workers started as torchrun starts them; one is killed mid-run: the other
// exits with one line naming the failure instead of waiting for ever.
TEST_F(DistributedCli, AWorkerThatDiesMakesTheOtherExitWithAOneLineError) {
  const fs::path out = dir_ / "run";
  const std::string env = "MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(free_local_port()) +
                          " WORLD_SIZE=2 RELNAV_DIST_TIMEOUT=60 ";
  const std::string cmd = std::string(RELNAV_BIN) + " train " + small + " --steps 100000000 --out " + out.string();
  const std::string script = "(" + env + "RANK=0 " + cmd + " > " + (dir_ / "o0").string() + " 2> " +
                             (dir_ / "e0").string() + " & p0=$!; " + env + "RANK=1 " + cmd + " > /dev/null 2> " +
                             (dir_ / "e1").string() + " & p1=$!; " +
                             "for i in $(seq 1200); do [ $(cat " + (out / "metrics.csv").string() +
                             " 2>/dev/null | wc -l) -ge 3 ] && break; sleep 0.1; done; kill -KILL $p1; " +
                             "t=$(date +%s.%N); wait $p0; echo $? > " + (dir_ / "code").string() +
                             "; awk \"BEGIN { print $(date +%s.%N) - $t }\" > " + (dir_ / "took").string() + ")";
  ASSERT_EQ(std::system(script.c_str()), 0);
  const std::string err = read_file(dir_ / "e0");
  EXPECT_EQ(read_file(dir_ / "code"), "2\n") << err;
  EXPECT_EQ(err.rfind("relnav: error: distributed training, worker 0 of 2: ", 0), 0u) << err;
  EXPECT_NE(err.find(" failed "), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  std::string took = read_file(dir_ / "took");
  took.erase(took.find_last_not_of(" \n") + 1);
  std::printf("worker 0 exited %s s after worker 1 was killed, saying: %s", took.c_str(), err.c_str());
  EXPECT_TRUE(fs::exists(out / "checkpoint.pt") || lines_of(out / "metrics.csv").size() >= 3);
}

}  // namespace
}  // namespace relnav
