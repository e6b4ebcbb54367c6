// Runs the real relnav binary, as a user would.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <string>

#include "sim/base/file_io.h"
#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

using Result = CliResult;
using Cli = CliTest;

TEST_F(Cli, Env2DWritesEveryFileOfEveryEpisode) {
  const fs::path out = dir_ / "eps";
  const Result r = run("env2d --seed 10 --count 3 --distractors 0:20 --dummy-types 3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote 3 episodes"), std::string::npos);
  for (int seed = 10; seed < 13; ++seed) {
    const fs::path ep = out / std::to_string(seed);
    for (const char* f : {"rgb.png", "graph.json", "graph.png", "episode.json"})
      EXPECT_TRUE(fs::is_regular_file(ep / f)) << ep / f;
    const auto episode = nlohmann::json::parse(read_file(ep / "episode.json"));
    EXPECT_EQ(episode["seed"], seed);
    EXPECT_TRUE(episode["correct_side"] == "left" || episode["correct_side"] == "right");
    const auto graph = nlohmann::json::parse(read_file(ep / "graph.json"));
    EXPECT_EQ(graph["nodes"].size(), episode["shapes"].size() + 1);
  }
  // Only the three episode folders: no temporaries left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 3);
}

TEST_F(Cli, Env2DIsDeterministicAcrossRuns) {
  ASSERT_EQ(run("env2d --seed 5 --count 2 --distractors 0:75 --out " + (dir_ / "a").string()).code, 0);
  ASSERT_EQ(run("env2d --seed 5 --count 2 --distractors 0:75 --out " + (dir_ / "b").string()).code, 0);
  for (const char* f : {"5/rgb.png", "5/graph.json", "5/episode.json", "6/rgb.png", "6/graph.png"})
    EXPECT_EQ(read_file(dir_ / "a" / f), read_file(dir_ / "b" / f)) << f;
}

TEST_F(Cli, BadInputIsOneLineErrorAndWritesNothing) {
  const std::string out = (dir_ / "never").string();
  expect_one_line_error(run("env2d --distractors 9:3 --out " + out), "MIN > MAX");
  expect_one_line_error(run("env2d --distractors -2:3 --out " + out), "negative");
  expect_one_line_error(run("env2d --count -1 --out " + out), "--count");
  expect_one_line_error(run("env2d --count 0 --out " + out), "--count");
  expect_one_line_error(run("env2d --dummy-types blob --out " + out), "unknown dummy type 'blob'");
  expect_one_line_error(run("env2d --dummy-types 9 --out " + out), "--dummy-types");
  expect_one_line_error(run("env2d --frobnicate --out " + out), "frobnicate");
  expect_one_line_error(run("env2d"), "--out");
  expect_one_line_error(run("nosuchcommand"), "nosuchcommand");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, NumbersAreParsedWhole_InRange_NeverWrapped) {
  const std::string out = (dir_ / "never").string();
  const std::string u64 = "is not an integer in 0..18446744073709551615";
  expect_one_line_error(run("env2d --seed -1 --out " + out), "--seed: '-1' " + u64);
  expect_one_line_error(run("env2d --seed 99999999999999999999 --out " + out), u64);
  expect_one_line_error(run("env2d --seed '' --out " + out), "--seed: '' " + u64);
  expect_one_line_error(run("env2d --seed 5x --out " + out), "--seed: '5x'");
  expect_one_line_error(run("env2d --count ' 3' --out " + out), "--count: ' 3' is not an integer in -2147483648..");
  expect_one_line_error(run("env2d --width 4294967360 --out " + out), "--width: '4294967360'");
  expect_one_line_error(run("scene3d --hfov nan --out " + out), "--hfov: 'nan' is not a finite number");
  expect_one_line_error(run("record --task 2d --policy random --fps inf --out " + out + ".mp4"),
                        "--fps: 'inf' is not a finite number");
  const std::string run_dir = (dir_ / "run").string();
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " num_envs=4294967304"),
                        "config key 'num_envs': '4294967304' is not an integer in -2147483648..2147483647");
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " seed=-1"),
                        "config key 'seed': '-1' " + u64);
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " lr=inf"), "config key 'lr': 'inf' is not a finite number");
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " ent_coef=nan"), "'nan' is not a finite number");
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " width=64.0"), "config key 'width': '64.0'");
  // A control character in what the user typed stays escaped on the one line.
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " \"width=$(printf '6\\n4')\""), "'6\\n4'");
  // So does one in a path, or in a command name.
  expect_one_line_error(run("train --config \"$(printf 'no\\nsuch.json')\" --out " + run_dir), "no\\nsuch.json");
  write_file_atomic(dir_ / "p\nq", std::string("a file, not a folder"));
  expect_one_line_error(run("env2d --out \"$(printf '" + dir_.string() + "/p\\nq')/sub\""), "p\\nq");
  expect_one_line_error(run("\"$(printf 'tr\\x01ain')\" --steps 1"), "unknown command 'tr\\x01ain'");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(run_dir));
}

TEST_F(Cli, ResourceBoundsAndHostileJsonAreRefusedBeforeAnythingStarts) {
  const std::string run_dir = (dir_ / "run").string(), out = (dir_ / "never").string();
  const std::string ck = (dir_ / "none.pt").string();
  expect_one_line_error(run("eval --checkpoint " + ck + " --threads 99999"), "--threads: '99999' is not an integer in 0..256");
  expect_one_line_error(run("eval --checkpoint " + ck + " --threads -1"), "--threads: '-1' is not an integer in 0..256");
  expect_one_line_error(run("eval --checkpoint " + ck + " --episodes 99999999999"),
                        "--episodes: '99999999999' is not an integer in 1..10000000");
  expect_one_line_error(run("train --threads 99999 --steps 10 --out " + run_dir), "--threads: '99999' is not an integer in 0..256");
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " threads=99999"), "config key 'threads' must be 0..256");
  expect_one_line_error(run("env2d --count 2000000 --out " + out), "--count: '2000000' is not an integer in 1..1000000");
  expect_one_line_error(run("record --task 2d --policy random --episodes 100000 --out " + out + ".mp4"),
                        "--episodes: '100000' is not an integer in 1..10000");
  // Model size: each width bounded, the ResNet's final layer and the whole model budgeted.
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " cnn_pool_grid=100"), "pool_grid must be 1..16");
  expect_one_line_error(run("train --steps 10 --out " + run_dir + " cnn_pool_grid=16 cnn_out=4096"),
                        "weights in the final linear layer, over 16,000,000");
  expect_one_line_error(run("train --model sg_td --steps 10 --out " + run_dir + " gnn_hidden=1024 gnn_layers=8"),
                        "parameters, over the budget of 50000000");
  // JSON nested without end, or with a key given twice, is refused in one line.
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "{\"a\": ";
  deep += "1" + std::string(100000, '}');
  write_file_atomic(dir_ / "deep.json", deep);
  expect_one_line_error(run("train --config " + (dir_ / "deep.json").string() + " --out " + run_dir),
                        "nested deeper than 64 levels");
  expect_one_line_error(run("sweep " + (dir_ / "deep.json").string() + " --dry-run --out " + out), "nested deeper than 64 levels");
  write_file_atomic(dir_ / "twice.json", std::string(R"({"steps": 10, "lr": 0.1, "lr": 0.2})"));
  expect_one_line_error(run("train --config " + (dir_ / "twice.json").string() + " --out " + run_dir),
                        "key \"lr\" appears twice in one object");
  write_file_atomic(dir_ / "jobs.json",
                    std::string(R"({"name": "j", "out": "o", "jobs": 1000000000000, "models": ["rgb"], "seeds": [1]})"));
  expect_one_line_error(run("sweep " + (dir_ / "jobs.json").string() + " --dry-run"),
                        "jobs (0: one per core) must be an integer in 0..256, not 1000000000000");
  expect_one_line_error(run("sweep " + (dir_ / "twice.json").string() + " --jobs 0"), "--jobs: '0' is not an integer in 1..256");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(run_dir));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// Reliability II: what would exhaust memory, or flood or cut an error line.
TEST_F(Cli, UnboundedAllocationsAndHostileValuesAreOneShortLine) {
  const std::string run_dir = (dir_ / "run").string(), out = (dir_ / "never").string();
  expect_one_line_error(run("train --config /dev/zero --out " + run_dir), "/dev/zero: not a regular file");
  expect_one_line_error(run("sweep /dev/zero --dry-run"), "/dev/zero: not a regular file");
  expect_one_line_error(run("train --task 2d --out " + run_dir + " width=4096 height=4096 num_envs=1024"),
                        "this run needs about");
  expect_one_line_error(run("train --task 2d --out " + run_dir + " num_envs=4 num_steps=100000000"),
                        "config key 'num_steps' must be 1..1000000");
  expect_one_line_error(run("train --task 2d --out " + run_dir + " update_epochs=1000000000"),
                        "config key 'update_epochs' must be 1..1000");
  // A rollout of a million steps of 4 envs: within the bounds, not within memory.
  expect_one_line_error(run("train --task 2d --out " + run_dir + " num_envs=4 num_steps=1000000"), "GiB this machine has available");
  // A 10 MB value is echoed cut short, with its length.
  write_file_atomic(dir_ / "long.json", "{\"model\": \"" + std::string(10'000'000, 'x') + "\"}");
  const Result long_model = run("train --config " + (dir_ / "long.json").string() + " --out " + run_dir);
  expect_one_line_error(long_model, "... (10000000 bytes)");
  EXPECT_LT(long_model.err.size(), 600u);
  write_file_atomic(dir_ / "nul.json", std::string(R"({"model": "rgb\u0000sg"})"));
  expect_one_line_error(run("train --config " + (dir_ / "nul.json").string() + " --out " + run_dir),
                        "a string holds a NUL character");
  write_file_atomic(dir_ / "raw.json", std::string("{\"steps\": 10}") + '\0' + "{");
  expect_one_line_error(run("train --config " + (dir_ / "raw.json").string() + " --out " + run_dir),
                        "a NUL byte at offset 13");
  EXPECT_FALSE(fs::exists(run_dir));
}

// No command replaces what relnav did not write: a user's file or folder
// where an episode folder would go is refused and left as it was.
TEST_F(Cli, Env2DNeverReplacesAUsersFileOrFolder) {
  const fs::path out = dir_ / "eps";
  fs::create_directories(out / "1");
  write_file_atomic(out / "1" / "mydata.txt", "mine");
  write_file_atomic(out / "0", "my file");
  for (const char* seed : {"0", "1"})
    expect_one_line_error(run("env2d --seed " + std::string(seed) + " --count 1 --out " + out.string()),
                          "will not replace " + (out / seed).string() + ": relnav did not write it");
  EXPECT_EQ(read_file(out / "0"), "my file");
  EXPECT_EQ(read_file(out / "1" / "mydata.txt"), "mine");
  // Its own folders it writes again.
  ASSERT_EQ(run("env2d --seed 2 --count 1 --out " + out.string()).code, 0);
  const Result again = run("env2d --seed 2 --count 1 --out " + out.string());
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(fs::exists(out / "2" / "rgb.png"));
}

TEST_F(Cli, BadModelKeysFailBeforeTheRunFolderExists) {
  const std::string out = (dir_ / "run").string();
  for (const char* kv : {"node_dim=0", "gnn_hidden=63", "gnn_heads=0", "goal_dim=-1", "ln_hidden=33", "head_hidden=0"}) {
    const std::string key = std::string(kv).substr(0, std::string(kv).find('='));
    expect_one_line_error(run("train --model rgb_sg_td --steps 10 --out " + out + " " + kv), key);
    EXPECT_FALSE(fs::exists(out)) << kv;
  }
}

TEST_F(Cli, UnwritableOutputIsOneLineError) {
  write_file_atomic(dir_ / "plainfile", std::string("x"));
  expect_one_line_error(run("env2d --out " + (dir_ / "plainfile" / "sub").string()), "plainfile");
  expect_one_line_error(run("env2d --out " + (dir_ / "plainfile").string()), "not a directory");
  EXPECT_EQ(read_file(dir_ / "plainfile"), "x");
}

TEST_F(Cli, TrainAndEvalRefuseBadInputInOneLine) {
  const std::string out = (dir_ / "run").string();
  expect_one_line_error(run("train --model cnn --steps 10 --out " + out), "unknown model");
  expect_one_line_error(run("train --steps 10 --out " + out + " learning_rate=1"),
                        "unknown config key 'learning_rate'");
  expect_one_line_error(run("train --steps 10 --out " + out + " lr=fast"), "'fast' is not a finite number");
  expect_one_line_error(run("train --distractors 5:1 --steps 10 --out " + out), "MIN > MAX");
  expect_one_line_error(run("train --task 4d --steps 10 --out " + out), "unknown task '4d'");
  expect_one_line_error(run("train --task 3d --steps 10 --out " + out + " curriculum_start_prob=2"),
                        "curriculum_start_prob must be in [0, 1]");
  expect_one_line_error(run("train --steps 10 --out " + out + " memory=lstm"), "'memory'");
  expect_one_line_error(run("train --steps 10 --out " + out + " memory=gru num_envs=5 num_minibatches=2"),
                        "divide num_envs");
  write_file_atomic(dir_ / "bad.json", std::string("{not json"));
  expect_one_line_error(run("train --config " + (dir_ / "bad.json").string() + " --out " + out), "not valid JSON");
  EXPECT_FALSE(fs::exists(out));
  expect_one_line_error(run("eval --checkpoint " + (dir_ / "none.pt").string()), "no such file");
  write_file_atomic(dir_ / "junk.pt", std::string("junk"));
  expect_one_line_error(run("eval --checkpoint " + (dir_ / "junk.pt").string()), "corrupt");
}

TEST_F(Cli, TrainThenEvalPrintsJson) {
  const fs::path out = dir_ / "run";
  const Result t = run("train --model sg_td --steps 128 --seed 2 --out " + out.string() + " num_envs=8 threads=1");
  ASSERT_EQ(t.code, 0) << t.err;
  for (const char* f : {"config.json", "metrics.csv", "checkpoint.pt"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const Result e = run("eval --checkpoint " + (out / "checkpoint.pt").string() + " --episodes 50 --seed 4");
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["episodes"], 50);
  EXPECT_GE(j["success_rate"].get<double>(), 0.0);
  EXPECT_LE(j["success_rate"].get<double>(), 1.0);
  EXPECT_EQ(j["model"], "sg_td");
}

// A full disk (here a file-size limit, which fails writes the same way) while
// training saves: a one-line error, and the checkpoint already on disk stays
// whole, with no temporary left beside it.
TEST_F(Cli, FullDiskWhileSavingKeepsTheOldCheckpoint) {
  const fs::path out = dir_ / "run";
  const std::string flags = " --model sg_td --steps 64 --seed 2 --out " + out.string() + " num_envs=8 threads=1";
  ASSERT_EQ(run("train" + flags).code, 0);
  const std::string before = read_file(out / "checkpoint.pt");
  ASSERT_GT(before.size(), 256u * 1024);  // far beyond the limit below
  // --resume of a finished run only saves its checkpoint again.
  expect_one_line_error(run("train --resume --out " + out.string(), "ulimit -f 64; "), "checkpoint.pt: File too large");
  EXPECT_EQ(read_file(out / "checkpoint.pt"), before);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(Cli, HelpExitsZero) {
  const Result r = run("env2d --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--distractors"), std::string::npos);
}

}  // namespace
}  // namespace relnav
