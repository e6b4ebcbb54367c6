// relnav sweep, report and attention, run as a user would.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/base/file_io.h"
#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using Result = CliResult;

class SweepCli : public CliTest {
 protected:
  // A tiny grid: one setting, sg_td, two seeds, a few updates each.
  fs::path write_sweep(int64_t steps, const std::string& extra = "") {
    const fs::path f = dir_ / "grid.json";
    write_file_atomic(f, "{\"name\": \"tiny\", \"out\": \"runs\", \"jobs\": 2," + extra +
                             " \"eval\": {\"episodes\": 20, \"seed\": 1},"
                             " \"common\": {\"steps\": " + std::to_string(steps) + ", \"num_envs\": 8},"
                             " \"settings\": {\"plain\": {\"distractors\": \"0:3\"}},"
                             " \"models\": [\"sg_td\"], \"seeds\": [1, 2]}");
    return f;
  }
  // Starts relnav in its own process group with stdout/stderr to files.
  pid_t start(const std::vector<std::string>& args) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);
      const int out = ::open((dir_ / "bg.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open((dir_ / "bg.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, 1);
      ::dup2(err, 2);
      std::vector<char*> argv{const_cast<char*>(RELNAV_BIN)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(RELNAV_BIN, argv.data());
      ::_exit(127);
    }
    return pid;
  }
  static int rows(const fs::path& csv) {
    std::ifstream in(csv);
    return static_cast<int>(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'));
  }
  // Waits (up to a minute) until `done` holds.
  template <class F>
  static bool wait_for(F done) {
    for (int i = 0; i < 6000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done();
  }
  static int exit_code(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // metrics.csv without its six timing columns (env_s .. wall_s).
  static std::vector<std::string> untimed(const fs::path& csv) {
    std::ifstream in(csv);
    std::vector<std::string> out;
    std::string line;
    while (std::getline(in, line)) {
      size_t cut = line.size();
      for (int k = 0; k < 6; ++k) cut = line.rfind(',', cut - 1);
      out.push_back(line.substr(0, cut));
    }
    return out;
  }
  fs::path run_dir(int seed) { return dir_ / "runs" / "plain" / "sg_td" / ("seed" + std::to_string(seed)); }
};

TEST_F(SweepCli, RunsEvaluatesAndResumesOnlyWhatIsUnfinished) {
  const fs::path f = write_sweep(32);
  const Result first = run("sweep " + f.string());
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_NE(first.out.find("2 runs done, 0 finished before, 0 failed"), std::string::npos) << first.out;
  for (int s : {1, 2}) {
    const json e = json::parse(read_file(run_dir(s) / "eval.json"));
    EXPECT_EQ(e["episodes"], 20);
    EXPECT_EQ(e["model"], "sg_td");
    EXPECT_EQ(json::parse(read_file(run_dir(s) / "run.json"))["seed"], s);
    EXPECT_FALSE(fs::exists(run_dir(s) / "eval.json.tmp"));
  }
  const auto stamp = fs::last_write_time(run_dir(1) / "checkpoint.pt");

  const Result again = run("sweep " + f.string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("0 runs done, 2 finished before"), std::string::npos) << again.out;

  fs::remove(run_dir(2) / "eval.json");  // a run that broke before its evaluation
  const Result resumed = run("sweep " + f.string());
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("1 runs done, 1 finished before"), std::string::npos) << resumed.out;
  EXPECT_NE(resumed.err.find("plain/sg_td/seed2: unfinished"), std::string::npos) << resumed.err;
  EXPECT_EQ(fs::last_write_time(run_dir(1) / "checkpoint.pt"), stamp);  // seed 1 untouched
  EXPECT_TRUE(fs::exists(run_dir(2) / "eval.json"));

  write_sweep(64);  // a changed grid reruns what it changes
  const Result changed = run("sweep " + f.string());
  ASSERT_EQ(changed.code, 0) << changed.err;
  EXPECT_NE(changed.out.find("2 runs done, 0 finished before"), std::string::npos) << changed.out;
  EXPECT_NE(changed.err.find("config changed"), std::string::npos) << changed.err;
  EXPECT_EQ(json::parse(read_file(run_dir(1) / "eval.json"))["trained_env_steps"], 64);
}

// eval.snapshots: each kept snapshot is evaluated too, before the final
// checkpoint, and a run missing one of them evaluates only that.
TEST_F(SweepCli, SnapshotsAreEvaluatedBesideTheFinalCheckpoint) {
  const fs::path f = dir_ / "grid.json";
  write_file_atomic(f, R"({"name": "snaps", "out": "runs", "jobs": 1, "eval": {"episodes": 20, "seed": 1, "snapshots": true},
      "common": {"steps": 48, "num_envs": 8, "snapshot_every": 16},
      "settings": {"plain": {"distractors": "0:3"}}, "models": ["sg_td"], "seeds": [1]})");
  const Result first = run("sweep " + f.string());
  ASSERT_EQ(first.code, 0) << first.err;
  const fs::path d = run_dir(1);
  for (int step : {16, 32}) {
    const json e = json::parse(read_file(d / "evals" / ("step_" + std::to_string(step) + ".json")));
    EXPECT_EQ(e["episodes"], 20) << step;
    EXPECT_EQ(e["trained_env_steps"], step);
  }
  EXPECT_TRUE(fs::exists(d / "snapshots" / "step_48.pt"));
  EXPECT_FALSE(fs::exists(d / "evals" / "step_48.json"));  // the final checkpoint's weights: eval.json
  EXPECT_EQ(json::parse(read_file(d / "eval.json"))["trained_env_steps"], 48);

  const auto stamp = fs::last_write_time(d / "checkpoint.pt");
  const std::string kept = read_file(d / "evals" / "step_32.json");
  fs::remove(d / "evals" / "step_16.json");
  const Result again = run("sweep " + f.string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("plain/sg_td/seed1: trained and evaluated; evaluating its snapshots"), std::string::npos)
      << again.err;
  EXPECT_NE(again.out.find("1 runs done, 0 finished before"), std::string::npos) << again.out;
  EXPECT_TRUE(fs::exists(d / "evals" / "step_16.json"));
  EXPECT_EQ(read_file(d / "evals" / "step_32.json"), kept);
  EXPECT_EQ(fs::last_write_time(d / "checkpoint.pt"), stamp);  // not trained again
  const Result third = run("sweep " + f.string());
  EXPECT_NE(third.out.find("0 runs done, 1 finished before"), std::string::npos) << third.out;
}

// One writer per run folder and per sweep folder: a second is refused in one
// line naming the first's pid, and the first goes on unharmed.
TEST_F(SweepCli, ASecondWriterOfTheSameFolderIsRefusedNamingTheFirst) {
  const fs::path own = dir_ / "run";
  const pid_t first = start({"train", "--model", "sg_td", "--distractors", "0:5", "--steps", "100000", "--seed", "4",
                             "--out", own.string(), "num_envs=8", "threads=1"});
  ASSERT_TRUE(wait_for([&] { return rows(own / "metrics.csv") >= 2; })) << read_file(dir_ / "bg.err");
  const std::string config = read_file(own / "config.json");
  const std::string holder = "is in use by another relnav process (pid " + std::to_string(first) + ")";
  expect_one_line_error(run("train --model sg_td --steps 64 --out " + own.string() + " num_envs=8 threads=1"),
                        holder);
  expect_one_line_error(run("train --resume --out " + own.string()), holder);
  EXPECT_EQ(read_file(own / "config.json"), config);
  ::kill(first, SIGINT);
  EXPECT_EQ(exit_code(first), 130);
  // Once it ended, the folder is free again. The stop may come while the
  // checkpoint loads (slow under sanitizers): it must still stop the run
  // (-k: a missed stop fails in a minute, not after the whole run).
  const Result resumed =
      run("train --resume --out " + own.string() + " --threads 1", "timeout --preserve-status -k 60 -s INT 3 ");
  EXPECT_EQ(resumed.code, 130) << resumed.err;
  EXPECT_EQ(resumed.err.find("in use"), std::string::npos) << resumed.err;

  const fs::path f = write_sweep(100000);
  const pid_t sweep = start({"sweep", f.string(), "--jobs", "1"});
  ASSERT_TRUE(wait_for([&] { return fs::exists(run_dir(1) / "metrics.csv"); })) << read_file(dir_ / "bg.err");
  expect_one_line_error(run("sweep " + f.string()), "runs is in use by another relnav process (pid " +
                                                        std::to_string(sweep) + ")");
  ::kill(-sweep, SIGINT);
  EXPECT_EQ(exit_code(sweep), 130);
}

// A video has one writer at a time too: a second recording of the same --out
// is refused naming the first; a killed recording's claim does not outlive it.
TEST_F(SweepCli, ASecondRecordingOfTheSameVideoIsRefusedNamingTheFirst) {
  const fs::path video = dir_ / "v.mp4";
  const pid_t first = start({"record", "--task", "3d", "--policy", "oracle", "--episodes", "500", "--out", video.string()});
  ASSERT_TRUE(wait_for([&] { return fs::exists(dir_ / ".v.tmp.mp4"); })) << read_file(dir_ / "bg.err");
  expect_one_line_error(run("record --task 3d --policy oracle --episodes 1 --out " + video.string()),
                        "v.mp4 is being written by another relnav process (pid " + std::to_string(first) + ")");
  ::kill(first, SIGKILL);
  (void)exit_code(first);
  EXPECT_FALSE(fs::exists(video));
  const Result again = run("record --task 3d --policy oracle --episodes 1 --out " + video.string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(fs::exists(video));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_TRUE(e.path().extension() != ".lock" && e.path().string().find(".tmp") == std::string::npos) << e.path();
}

TEST_F(SweepCli, SigintDuringTrainingSavesAndResumeEndsLikeAnUnbrokenRun) {
  const std::string flags = "--model sg_td --distractors 0:5 --steps 1200 --seed 4";
  ASSERT_EQ(run("train " + flags + " --out " + (dir_ / "whole").string() + " num_envs=8 threads=1").code, 0);
  const fs::path out = dir_ / "split";
  const pid_t pid = start({"train", "--model", "sg_td", "--distractors", "0:5", "--steps", "1200", "--seed", "4",
                           "--out", out.string(), "num_envs=8", "threads=1"});
  ASSERT_TRUE(wait_for([&] { return rows(out / "metrics.csv") >= 5; }));
  ::kill(pid, SIGINT);
  EXPECT_EQ(exit_code(pid), 130) << read_file(dir_ / "bg.err");
  EXPECT_NE(read_file(dir_ / "bg.out").find("resume with: relnav train --resume --out"), std::string::npos);
  const int stopped_rows = rows(out / "metrics.csv");
  EXPECT_LT(stopped_rows, 76);  // stopped before the end (75 updates + header)
  expect_one_line_error(run("train --resume --out " + out.string() + " --steps 5"), "drop --steps");
  const Result r = run("train --resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(untimed(out / "metrics.csv"), untimed(dir_ / "whole" / "metrics.csv"));
  EXPECT_EQ(read_file(out / "config.json"), read_file(dir_ / "whole" / "config.json"));
}

TEST_F(SweepCli, InterruptedSweepResumesItsRunsFromTheirCheckpoints) {
  const fs::path f = write_sweep(1200, " \"threads_per_run\": 1,");
  // checkpoint_every comes from the defaults (5000) unless set: make resume points often.
  std::string text = read_file(f);
  text.replace(text.find("\"num_envs\": 8"), 13, "\"num_envs\": 8, \"checkpoint_every\": 160");
  write_file_atomic(f, text);
  const pid_t pid = start({"sweep", f.string()});
  ASSERT_TRUE(wait_for([&] { return fs::exists(run_dir(1) / "checkpoint.pt") && fs::exists(run_dir(2) / "checkpoint.pt"); }));
  ::kill(-pid, SIGINT);  // the terminal's way: the whole process group
  EXPECT_EQ(exit_code(pid), 130) << read_file(dir_ / "bg.err");
  EXPECT_NE(read_file(dir_ / "bg.out").find("interrupted"), std::string::npos);
  EXPECT_FALSE(fs::exists(run_dir(1) / "eval.json"));
  const Result r = run("sweep " + f.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("plain/sg_td/seed1: unfinished, resuming from its checkpoint"), std::string::npos) << r.err;
  for (int s : {1, 2}) {
    EXPECT_EQ(rows(run_dir(s) / "metrics.csv"), 76);
    EXPECT_EQ(json::parse(read_file(run_dir(s) / "eval.json"))["trained_env_steps"], 1200);
  }
}

TEST_F(SweepCli, AFailedRunIsReportedWithItsLogAndTheOthersFinish) {
  const fs::path f = write_sweep(32);
  fs::create_directories(run_dir(1) / "metrics.csv");  // a folder where training must write a file
  const Result r = run("sweep " + f.string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("1 runs done, 0 finished before, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("FAILED plain/sg_td/seed1: training ended with exit code 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metrics.csv"), std::string::npos) << r.err;  // the end of its log
  EXPECT_FALSE(fs::exists(run_dir(1) / "eval.json"));
  EXPECT_TRUE(fs::exists(run_dir(2) / "eval.json"));
}

TEST_F(SweepCli, BadSweepFilesAreOneLineErrorsAndStartNothing) {
  const fs::path f = dir_ / "bad.json";
  auto check = [&](const std::string& text, const std::string& needle) {
    write_file_atomic(f, text);
    expect_one_line_error(run("sweep " + f.string()), needle);
    EXPECT_FALSE(fs::exists(dir_ / "runs")) << text;
  };
  check("{not json", "not valid JSON");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "colour": 1})", "unknown field 'colour'");
  check(R"({"out": "runs", "seeds": [1]})", "models must be");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [-1]})", "seeds must be");
  check(R"({"out": "runs", "models": ["cnn"], "seeds": [1]})", "unknown model 'cnn'");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "settings": {"a/b": {}}})", "setting name 'a/b'");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "common": {"lr": "fast"}})", "lr");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "eval": {"episodes": 0}})", "eval.episodes");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "eval": {"episodez": 5}})", "unknown field 'eval.episodez'");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "eval": {"snapshots": 1}})", "eval.snapshots must be true");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "eval": {"snapshots": true}})", "set snapshot_every");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1], "common": {"width": 4096, "height": 4096, "num_envs": 1024}})",
        "1 runs at once need about");
  check(R"({"out": "runs", "models": ["x/y"], "seeds": [1], "per_model": {"x/y": {"model": "sg"}}})",
        "model name 'x/y'");
  check(R"({"out": "runs", "models": ["v"], "seeds": [1], "per_model": {"v": {"model": 3}}})",
        "per_model.v.model must be a model name");
  check(R"({"out": "runs", "models": ["v"], "seeds": [1], "per_model": {"v": {"memory": "gru"}}})",
        "unknown model 'v'");
  check(R"({"out": "runs", "models": ["sg"], "seeds": [1, 2, 1]})", "seeds: 1 is listed twice");
  check(R"({"out": "runs", "models": ["sg", "sg"], "seeds": [1]})", "models: \"sg\" is listed twice");
  expect_one_line_error(run("sweep " + (dir_ / "none.json").string()), "none.json");
}

// Also: eval.policy "sample" evaluates with sampled actions and the report says so.
TEST_F(SweepCli, AVariantTrainsItsModelWithItsOwnKeysInItsOwnFolder) {
  const fs::path f = dir_ / "variants.json";
  write_file_atomic(f, R"({"out": "runs", "eval": {"episodes": 5, "policy": "sample"},
      "common": {"steps": 32, "num_envs": 4, "num_minibatches": 2},
      "models": ["sg", "sg_gru"], "seeds": [1],
      "per_model": {"sg_gru": {"model": "sg", "memory": "gru"}}})");
  const Result r = run("sweep " + f.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json plain = json::parse(read_file(dir_ / "runs/default/sg/seed1/config.json"));
  const json variant = json::parse(read_file(dir_ / "runs/default/sg_gru/seed1/config.json"));
  EXPECT_EQ(plain["model"], "sg");
  EXPECT_EQ(plain["memory"], "none");
  EXPECT_EQ(variant["model"], "sg");
  EXPECT_EQ(variant["memory"], "gru");
  const json ev = json::parse(read_file(dir_ / "runs/default/sg_gru/seed1/eval.json"));
  EXPECT_EQ(ev["policy"], "sample");
  // The report keeps the variant apart from its model.
  const Result rep = run("report " + (dir_ / "runs").string() + " --no-plots");
  ASSERT_EQ(rep.code, 0) << rep.err;
  const std::string md = read_file(dir_ / "runs" / "summary.md");
  EXPECT_NE(md.find("| sg | "), std::string::npos) << md;
  EXPECT_NE(md.find("| sg_gru | "), std::string::npos) << md;
  EXPECT_NE(md.find("Eval SR: sampled-action success rate on 5 held-out episodes"), std::string::npos) << md;
  // The settings block (the sweep's run.json) holds a 2D run's keys, not the 3D ones.
  EXPECT_NE(md.find("\"num_envs\": 4"), std::string::npos) << md;
  EXPECT_EQ(md.find("curriculum_far_prob"), std::string::npos) << md;
}

// Three hand-written runs of one model: SR 0.9, 0.8, 1.0 -> 0.900 +- 0.100.
TEST_F(SweepCli, ReportAggregatesRunsIntoCsvMarkdownAndPlots) {
  const double srs[] = {0.9, 0.8, 1.0};
  for (int s = 1; s <= 3; ++s) {
    const fs::path d = dir_ / "sw" / "easy" / "sg" / ("seed" + std::to_string(s));
    fs::create_directories(d);
    write_file_atomic(d / "config.json",
                      json{{"model", "sg"}, {"seed", s}, {"task", "2d"}, {"width", 96}, {"room_reward", 0.0}}.dump());
    write_file_atomic(d / "metrics.csv",
                      "update,env_steps,episodes,success_rate,wall_s\n1,100,100,0.5,1.0\n2,200,200,0.75,2.0\n"
                      "3,300,300," + std::to_string(srs[s - 1]) + ",3.0\n");
    write_file_atomic(d / "eval.json",
                      json{{"success_rate", srs[s - 1]}, {"std_error", 0.01}, {"episodes", 1000}}.dump());
  }
  write_file_atomic(dir_ / "ref.json",
                    std::string(R"({"title": "T", "settings": {"easy": {"title": "Easy table", "models": {"sg": "0.950"}}}})"));
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() +
                       " --name tables --reference " + (dir_ / "ref.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = read_file(dir_ / "rep" / "tables.md");
  EXPECT_NE(md.find("## Easy table"), std::string::npos) << md;
  // Seeds 1 and 3 reach training SR 0.9 at 300 steps; seed 2 never does.
  EXPECT_NE(md.find("| sg | 0.900 ± 0.100 | 3/3 | 0.950 | 300 (2/3 seeds) | 300 | 3 s |"), std::string::npos) << md;
  // What made the page, and what each table measures.
  for (const std::string& line : {"- command: `relnav report " + (dir_ / "sw").string() + " --out ",
                                 std::string("- relnav: commit "), std::string("- machine: "), std::string("- written: 20"),
                                 std::string("- runs: 3 trained (0.00 h of training wall time in all), 0 scripted"),
                                 std::string("Eval SR: greedy success rate on 1,000 held-out episodes, never seen in "
                                             "training, each from the task's standard start; mean ± sample std over 3 seeds."),
                                 std::string("<details><summary>Settings of this table's runs")})
    EXPECT_NE(md.find(line), std::string::npos) << line << "\n" << md;
  // The settings block holds the keys the run's task reads: a 2D run's, not the 3D room reward.
  EXPECT_NE(md.find("\"width\": 96"), std::string::npos) << md;
  EXPECT_EQ(md.find("room_reward"), std::string::npos) << md;
  const std::string html = read_file(dir_ / "rep" / "tables.html");
  EXPECT_NE(html.find("<table class=\"made-by\">"), std::string::npos);
  EXPECT_NE(html.find("Eval SR: greedy success rate on 1,000"), std::string::npos);
  // Without a reference the title names the runs' folder and its settings.
  ASSERT_EQ(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "plain").string() + " --no-plots").code, 0);
  EXPECT_EQ(read_file(dir_ / "plain" / "summary.md").rfind("# Runs of sw: easy\n", 0), 0u);
  const std::string csv = read_file(dir_ / "rep" / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  EXPECT_NE(csv.find("easy,sg,2,300,3.0,0.8000,0.8000,0.0100,1000,"), std::string::npos) << csv;
  const cv::Mat png = cv::imread((dir_ / "rep" / "sr_easy.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 900);
  // The curve data: at 300 steps the mean of the three seeds' last values.
  const std::string dat = read_file(dir_ / "rep" / "sr_easy.dat");
  EXPECT_NE(dat.find("300 0.90000 0.80000 1.00000"), std::string::npos) << dat;

  // All or nothing: a report that cannot be finished (a file-size limit, as
  // a full disk) leaves the earlier one as it was, and no temporaries.
  const auto before = snapshot(dir_ / "rep");
  for (const char* limit : {"ulimit -f 4; ", "ulimit -f 40; "}) {
    const Result full = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() +
                            " --name tables", limit);
    expect_one_line_error(full, (dir_ / "rep").string() + "/");
    EXPECT_EQ(full.err.find(".tables-report"), std::string::npos) << full.err;
    EXPECT_EQ(snapshot(dir_ / "rep"), before) << limit;
  }

  fs::create_directories(dir_ / "empty");
  expect_one_line_error(run("report " + (dir_ / "empty").string()), "no runs to report");
  // A name that would leave --out is refused before anything is written.
  for (const std::string name : {"../../x/y", "a/b", "..", ""}) {
    expect_one_line_error(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "named").string() +
                              " --name '" + name + "'"),
                          "report name '" + name + "' may hold only");
    EXPECT_FALSE(fs::exists(dir_ / "named")) << name;
  }
}

// A 3D setting: SPL, episode length and outcome counts from eval.json,
// training speed and SPL curves from metrics.csv, and a scripted policy's row.
TEST_F(SweepCli, ReportShowsSplSpeedAndScriptedPolicies) {
  for (int s = 1; s <= 2; ++s) {
    const fs::path d = dir_ / "sw" / "nav" / "rgbd" / ("seed" + std::to_string(s));
    fs::create_directories(d);
    write_file_atomic(d / "config.json", json{{"model", "rgbd"}, {"seed", s}}.dump());
    write_file_atomic(d / "metrics.csv",
                      "update,env_steps,episodes,success_rate,spl,steps_per_s,wall_s\n"
                      "1,100,10,0.5,0.2,90,1.0\n2,200,20," + std::string(s == 1 ? "0.95" : "0.85") + ",0.6," +
                          std::to_string(100 + 20 * s) + ",2.0\n");
    write_file_atomic(d / "eval.json", json{{"success_rate", 0.5 + 0.1 * s}, {"std_error", 0.01}, {"episodes", 100},
                                            {"spl", 0.3 + 0.1 * s}, {"episode_length", 10.0 + 2 * s},
                                            {"outcomes", {{"target", 50 + 10 * s}, {"twin", 20 - 10 * s},
                                                          {"nothing_in_reach", 25}, {"step_limit", 5 + s}}}}
                                           .dump());
  }
  fs::create_directories(dir_ / "sw" / "nav" / "oracle");
  write_file_atomic(dir_ / "sw" / "nav" / "oracle" / "eval.json",
                    json{{"policy", "oracle"}, {"success_rate", 1.0}, {"std_error", 0.0}, {"episodes", 100},
                         {"spl", 0.79}, {"episode_length", 9.75},
                         {"outcomes", {{"target", 100}, {"twin", 0}, {"nothing_in_reach", 0}, {"step_limit", 0}}}}
                        .dump());
  fs::create_directories(dir_ / "sw" / "nav" / "other");  // an eval.json of no scripted policy: not a row
  write_file_atomic(dir_ / "sw" / "nav" / "other" / "eval.json", json{{"success_rate", 1.0}}.dump());
  fs::create_directories(dir_ / "sw" / "scene3d" / "0");  // a scene folder as scene3d writes it
  for (const char* f : {"rgb.png", "graph.png"})
    cv::imwrite((dir_ / "sw" / "scene3d" / "0" / f).string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 255)));
  // Videos in the sweep and beside the page are embedded; another page's, in
  // a folder below this page's, are not (bench/results holds several pages).
  fs::create_directories(dir_ / "rep" / "other_page");
  write_file_atomic(dir_ / "sw" / "nav" / "in_sweep.mp4", "v1");
  write_file_atomic(dir_ / "rep" / "beside.mp4", "v2");
  write_file_atomic(dir_ / "rep" / "other_page" / "other.mp4", "v3");
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() + " --name t");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = read_file(dir_ / "rep" / "t.html");
  EXPECT_NE(html.find("<h3>in_sweep.mp4</h3>"), std::string::npos);
  EXPECT_NE(html.find("<h3>beside.mp4</h3>"), std::string::npos);
  EXPECT_EQ(html.find("other.mp4"), std::string::npos);
  const size_t scenes = html.find("Scenes and their scene graphs");
  ASSERT_NE(scenes, std::string::npos);
  EXPECT_NE(html.find("<h3>scene3d/0</h3>", scenes), std::string::npos);
  EXPECT_NE(html.find("alt=\"graph.png\" src=\"data:image/png;base64,", scenes), std::string::npos);
  const std::string md = read_file(dir_ / "rep" / "t.md");
  EXPECT_NE(md.find("| model | SR (ours) | seeds | SPL | episode length |"
                    " episodes ending at target / twin / nothing in reach / step limit |"
                    " env steps to training SR 0.9 | env steps per run | train time per run | env steps/s |"),
            std::string::npos)
      << md;
  // Outcome counts are the seeds' means: target (60 + 70) / 2, twin (10 + 0) / 2.
  EXPECT_NE(md.find("| rgbd | 0.650 ± 0.071 | 2/2 | 0.450 ± 0.071 | 13.0 ± 1.4 | 65 / 5 / 25 / 6 |"
                    " 200 (1/2 seeds) | 200 | 2 s | 130 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| oracle policy | 1.000 (s.e. 0.000) | — | 0.790 | 9.8 | 100 / 0 / 0 / 0 | no training | — | — | — |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("other"), std::string::npos) << md;
  const std::string dat = read_file(dir_ / "rep" / "spl_nav.dat");
  EXPECT_NE(dat.find("200 0.60000 0.60000 0.60000"), std::string::npos) << dat;
  const std::string csv = read_file(dir_ / "rep" / "summary.csv");
  EXPECT_NE(csv.find("nav,oracle,,,,,1.0000,0.0000,100,0.7900,9.75,,,100,0,0,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("nav,rgbd,1,200,2.0,0.9500,0.6000,0.0100,100,0.4000,12.00,120.0,200,60,10,25,6,"),
            std::string::npos)
      << csv;
  expect_one_line_error(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() +
                            " --sr-mark 1.5"),
                        "--sr-mark");
  // An outcomes object short of a count is named in one line.
  write_file_atomic(dir_ / "sw" / "nav" / "oracle" / "eval.json",
                    json{{"policy", "oracle"}, {"success_rate", 1.0}, {"std_error", 0.0}, {"episodes", 100},
                         {"outcomes", {{"target", 100}}}}
                        .dump());
  expect_one_line_error(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string()),
                        "outcomes needs the counts target, twin, nothing_in_reach and step_limit");
}

// The exploratory task's evaluations count the episodes reaching the goal's
// room: a column of its share, mean ± std over seeds, in the table and the CSV.
TEST_F(SweepCli, ReportShowsTheShareOfEpisodesReachingTheGoalsRoom) {
  const json outcomes = {{"target", 10}, {"twin", 5}, {"nothing_in_reach", 5}, {"step_limit", 80}};
  for (int s = 1; s <= 2; ++s) {
    const fs::path d = dir_ / "sw" / "home" / "rgbd" / ("seed" + std::to_string(s));
    fs::create_directories(d);
    write_file_atomic(d / "config.json", json{{"model", "rgbd"}, {"seed", s}}.dump());
    write_file_atomic(d / "metrics.csv", "update,env_steps,episodes,success_rate,wall_s\n1,100,10,0.1,1.0\n");
    write_file_atomic(d / "eval.json", json{{"success_rate", 0.1}, {"std_error", 0.03}, {"episodes", 100},
                                            {"spl", 0.05}, {"episode_length", 450.0}, {"outcomes", outcomes},
                                            {"goal_room_entered", 10 + 20 * s}, {"rooms_entered", 2.5}}
                                           .dump());
  }
  const fs::path oracle = dir_ / "sw" / "home" / "oracle";
  fs::create_directories(oracle);
  auto write_oracle = [&](int reached) {
    write_file_atomic(oracle / "eval.json",
                      json{{"policy", "oracle"}, {"success_rate", 1.0}, {"std_error", 0.0}, {"episodes", 100},
                           {"spl", 0.9}, {"episode_length", 120.0}, {"goal_room_entered", reached}}
                          .dump());
  };
  write_oracle(100);
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() + " --no-plots");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = read_file(dir_ / "rep" / "summary.md");
  EXPECT_NE(md.find(" | episodes ending at target / twin / nothing in reach / step limit |"
                    " share of episodes reaching the goal's room | env steps to training SR"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| rgbd | 0.100 ± 0.000 | 2/2 | 0.050 ± 0.000 | 450.0 ± 0.0 | 10 / 5 / 5 / 80 | 0.400 ± 0.141 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| oracle policy | 1.000 (s.e. 0.000) | — | 0.900 | 120.0 | — | 1.000 | no training |"),
            std::string::npos)
      << md;
  const std::string csv = read_file(dir_ / "rep" / "summary.csv");
  EXPECT_NE(csv.find(",outcome_step_limit,eval_goal_room_rate,dir\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",10,5,5,80,0.3000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",10,5,5,80,0.5000,"), std::string::npos) << csv;
  // More episodes reaching the room than were played is named in one line.
  write_oracle(101);
  expect_one_line_error(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string()),
                        "goal_room_entered must be a count of at most its episodes");
}

// Runs that evaluated their snapshots (eval.snapshots): eval SR against
// training time, each seed's time to SR 0.90 and 0.95.
TEST_F(SweepCli, ReportShowsTimeToAGoodPolicyFromSnapshotEvaluations) {
  const double srs[2][3] = {{0.5, 0.91, 0.96}, {0.4, 0.8, 0.93}};
  for (int s = 1; s <= 2; ++s) {
    const fs::path d = dir_ / "sw" / "nav" / "rgbd" / ("seed" + std::to_string(s));
    fs::create_directories(d / "evals");
    write_file_atomic(d / "config.json", json{{"model", "rgbd"}, {"seed", s}}.dump());
    write_file_atomic(d / "metrics.csv",
                      "update,env_steps,episodes,success_rate,wall_s\n1,100,10,0.5,60\n2,200,20,0.6,130\n"
                      "3,300,30,0.7,200\n");
    for (int k = 0; k < 2; ++k)
      write_file_atomic(d / "evals" / ("step_" + std::to_string(100 * (k + 1)) + ".json"),
                        json{{"success_rate", srs[s - 1][k]}, {"trained_env_steps", 100 * (k + 1)}}.dump());
    write_file_atomic(d / "eval.json", json{{"success_rate", srs[s - 1][2]}, {"std_error", 0.01}, {"episodes", 100},
                                            {"trained_env_steps", 300}}.dump());
  }
  const fs::path plain = dir_ / "sw" / "nav" / "sg" / "seed1";  // no snapshot evaluations: no row
  fs::create_directories(plain);
  write_file_atomic(plain / "config.json", json{{"model", "sg"}, {"seed", 1}}.dump());
  write_file_atomic(plain / "metrics.csv", "update,env_steps,episodes,success_rate,wall_s\n1,100,10,0.5,60\n");
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() + " --name t");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = read_file(dir_ / "rep" / "t.md");
  EXPECT_NE(md.find("## Time to a good policy"), std::string::npos) << md;
  EXPECT_NE(md.find("| nav | rgbd | 1, 2 | 0.945 ± 0.021 | 130 s, 200 s | 200 s, not reached | 0.945 (200 s) |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| nav | sg |"), std::string::npos) << md;
  EXPECT_NE(md.find("![eval SR vs training wall time](eval_sr_by_time.png)"), std::string::npos) << md;
  const std::string dat = read_file(dir_ / "rep" / "eval_sr_by_time.dat");
  EXPECT_NE(dat.find("60 0.45000 0.37929 0.52071"), std::string::npos) << dat;
  EXPECT_NE(dat.find("200 0.94500 0.92379 0.96621"), std::string::npos) << dat;
  EXPECT_FALSE(cv::imread((dir_ / "rep" / "eval_sr_by_time.png").string()).empty());

  write_file_atomic(dir_ / "sw" / "nav" / "rgbd" / "seed2" / "evals" / "step_100.json", "{\"success_rate\": 1}");
  expect_one_line_error(run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() + " --name t"),
                        "step_100.json: no success_rate/trained_env_steps");
}

// A sweep with failed runs still gets its report: what can be drawn is, and
// the seeds column says how many runs were evaluated.
TEST_F(SweepCli, ReportDrawsWhatItCanOfASweepWithFailedRuns) {
  auto add = [&](const std::string& setting, int seed, const std::string& rows, bool evaluated) {
    const fs::path d = dir_ / "sw" / setting / "sg" / ("seed" + std::to_string(seed));
    fs::create_directories(d);
    write_file_atomic(d / "config.json", json{{"model", "sg"}, {"seed", seed}}.dump());
    write_file_atomic(d / "metrics.csv", "update,env_steps,episodes,success_rate,wall_s\n" + rows);
    if (evaluated)
      write_file_atomic(d / "eval.json", json{{"success_rate", 0.9}, {"std_error", 0.01}, {"episodes", 10}}.dump());
  };
  add("mixed", 1, "1,100,10,0.5,1.0\n", false);  // failed after its first update
  add("mixed", 2, "1,100,10,0.5,1.0\n2,200,20,0.8,2.0\n", true);
  add("lost", 1, "", false);  // failed before its first row
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() + " --name t");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = read_file(dir_ / "rep" / "t.md");
  EXPECT_NE(md.find("| sg | 0.900 ± 0.000 | 1/2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sg | not evaluated | 0/1 |"), std::string::npos) << md;
  const std::string dat = read_file(dir_ / "rep" / "sr_mixed.dat");
  EXPECT_NE(dat.find("# sg (1 of 2 seeds)"), std::string::npos) << dat;
  EXPECT_NE(dat.find("200 0.80000"), std::string::npos) << dat;  // the evaluated seed's whole curve
  EXPECT_FALSE(fs::exists(dir_ / "rep" / "sr_lost.png"));
  EXPECT_EQ(md.find("sr_lost.png"), std::string::npos) << md;
}

TEST_F(SweepCli, ReportFollowsTheReferencesOrderOfSettingsAndModels) {
  for (const char* setting : {"alpha", "zeta"})
    for (const char* model : {"rgb_sg_ln", "rgb", "rgb_sg_td", "sg"}) {
      const fs::path d = dir_ / "sw" / setting / model / "seed1";
      fs::create_directories(d);
      write_file_atomic(d / "config.json", json{{"model", model}, {"seed", 1}}.dump());
      write_file_atomic(d / "metrics.csv", "update,env_steps,episodes,success_rate,wall_s\n1,100,100,0.5,1.0\n");
    }
  // Keys out of alphabetical order: the tables must keep this order, not sort.
  write_file_atomic(dir_ / "ref.json", std::string(R"({"model_titles": {"rgb": "RGB", "rgb_sg_td": "TD", "rgb_sg_ln": "LN"},
      "settings": {"zeta": {"title": "Zeta table"}, "alpha": {"title": "Alpha table"}}})"));
  const Result r = run("report " + (dir_ / "sw").string() + " --out " + (dir_ / "rep").string() +
                       " --name tables --reference " + (dir_ / "ref.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = read_file(dir_ / "rep" / "tables.md");
  const size_t zeta = md.find("## Zeta table"), alpha = md.find("## Alpha table");
  ASSERT_NE(zeta, std::string::npos) << md;
  ASSERT_NE(alpha, std::string::npos) << md;
  EXPECT_LT(zeta, alpha) << md;
  const size_t rgb = md.find("| RGB |", zeta), td = md.find("| TD |", zeta), ln = md.find("| LN |", zeta),
               sg = md.find("| sg |", zeta);
  EXPECT_LT(rgb, td) << md;
  EXPECT_LT(td, ln) << md;
  EXPECT_LT(ln, sg) << "models the reference does not name come last\n" << md;
  EXPECT_LT(sg, alpha) << md;
}

TEST_F(SweepCli, AttentionFigureHasOnePanelPerCheckpoint) {
  const fs::path runp = dir_ / "ln";
  const Result t = run("train --model sg_ln --distractors 0:10 --steps 96 --seed 1 --out " + runp.string() +
                       " num_envs=8 threads=1 snapshot_every=32");
  ASSERT_EQ(t.code, 0) << t.err;
  const Result a = run("attention --run " + runp.string() + " --out " + (dir_ / "att.png").string() +
                       " --panels 3 --scale 2");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("attention over 3 checkpoints (steps 32..96)"), std::string::npos) << a.out;
  const cv::Mat img = cv::imread((dir_ / "att.png").string());
  ASSERT_FALSE(img.empty());
  // Three 128 px scenes at scale 2, 8 px apart, or the header's width where that is wider.
  EXPECT_GE(img.cols, 8 + 3 * (256 + 8));
  EXPECT_LE(img.cols, 8 + 4 * (256 + 8));

  // A task-driven model's weights are a fixed mask: one panel, the last checkpoint's.
  const fs::path tdp = dir_ / "td";
  ASSERT_EQ(run("train --model sg_td --distractors 0:10 --steps 96 --seed 1 --out " + tdp.string() +
                " num_envs=8 threads=1 snapshot_every=32")
                .code,
            0);
  const Result td = run("attention --run " + tdp.string() + " --out " + (dir_ / "td.png").string() + " --panels 3");
  ASSERT_EQ(td.code, 0) << td.err;
  EXPECT_NE(td.out.find("attention over 1 checkpoints (steps 96..96)"), std::string::npos) << td.out;

  const fs::path plain = dir_ / "plain";
  ASSERT_EQ(run("train --model sg --steps 32 --out " + plain.string() + " num_envs=8 threads=1").code, 0);
  expect_one_line_error(run("attention --run " + plain.string() + " --out " + (dir_ / "x.png").string()),
                        "has no node attention");
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

// A 3D run's figure follows one episode of its last checkpoint: the view over
// the growing graph at evenly spaced steps, the first and the last among them.
TEST_F(SweepCli, AttentionFigureOfA3DRunFollowsOneEpisode) {
  const fs::path runp = dir_ / "ln3d";
  const Result t = run("train --task 3d --model sg_ln --steps 32 --seed 1 --out " + runp.string() +
                       " num_envs=2 num_steps=16 threads=1 width=32 height=32 max_episode_steps=9"
                       " curriculum_start_prob=0");
  ASSERT_EQ(t.code, 0) << t.err;
  const Result a = run("attention --run " + runp.string() + " --out " + (dir_ / "att3d.png").string() +
                       " --panels 3 --scale 1");
  ASSERT_EQ(a.code, 0) << a.err;
  const size_t at = a.out.find("attention over ");
  ASSERT_NE(at, std::string::npos) << a.out;
  int panels = 0, first = -1, last = -1;
  ASSERT_EQ(std::sscanf(a.out.c_str() + at, "attention over %d steps of episode 0 (steps %d..%d)", &panels, &first,
                        &last),
            3)
      << a.out;
  EXPECT_EQ(first, 0);
  EXPECT_LE(last, 8);  // a step limit of 9: steps 0..8
  EXPECT_EQ(panels, std::min(3, last + 1));
  const cv::Mat img = cv::imread((dir_ / "att3d.png").string());
  ASSERT_FALSE(img.empty());
  // Each panel: the 128 px view over the 128 px graph; a header and captions.
  EXPECT_EQ(img.rows, 46 + 2 * 128 + 58);
  EXPECT_GE(img.cols, 8 + panels * (128 + 8));
}

}  // namespace
}  // namespace relnav
