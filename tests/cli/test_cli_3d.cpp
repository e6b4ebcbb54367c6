// relnav scene3d, run as a user would.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/base/file_io.h"
#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

using Cli3D = CliTest;

TEST_F(Cli3D, Scene3DWritesEveryFileAndStateIdsMatchSegmentation) {
  const fs::path out = dir_ / "scenes";
  const CliResult r = run("scene3d --seed 3 --distractors 6 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote 1 scene"), std::string::npos) << r.out;
  const fs::path ep = out / "3";
  for (const char* f : {"rgb.png", "depth.png", "seg.png", "graph.json", "graph.png", "topdown.png", "state.json"})
    EXPECT_TRUE(fs::is_regular_file(ep / f)) << ep / f;
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);  // no temporaries

  const auto state = nlohmann::json::parse(read_file(ep / "state.json"));
  EXPECT_EQ(state["seed"], 3);
  EXPECT_GE(state["attempts"].get<int>(), 1);
  EXPECT_EQ(state["camera"]["width"], 128);
  std::set<int> ids;
  for (const auto& b : state["bodies"]) ids.insert(b["id"].get<int>());
  EXPECT_EQ(ids.size(), state["bodies"].size());
  EXPECT_EQ(state["bodies"].size(), 5u + 2 + 2 + 6);  // room, furniture, target + twin, distractors

  const cv::Mat seg = cv::imread((ep / "seg.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(seg.type(), CV_16UC1);
  ASSERT_EQ(seg.rows, 128);
  std::set<int> seen;
  for (int y = 0; y < seg.rows; ++y)
    for (int x = 0; x < seg.cols; ++x)
      if (const int id = seg.at<uint16_t>(y, x)) seen.insert(id);
  for (int id : seen) EXPECT_TRUE(ids.count(id)) << "seg id " << id << " is no body";
  EXPECT_TRUE(seen.count(state["target_id"].get<int>()));
  EXPECT_TRUE(seen.count(state["twin_id"].get<int>()));

  const cv::Mat depth = cv::imread((ep / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  for (int y = 0; y < seg.rows; ++y)
    for (int x = 0; x < seg.cols; ++x)
      EXPECT_EQ(depth.at<uint16_t>(y, x) == 0, seg.at<uint16_t>(y, x) == 0) << y << "," << x;
  const cv::Mat rgb = cv::imread((ep / "rgb.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(cv::imread((ep / "topdown.png").string()).cols, 512);

  const auto graph = nlohmann::json::parse(read_file(ep / "graph.json"));
  int with_body = 0;
  for (const auto& n : graph["nodes"])
    if (n.contains("body_id")) {
      EXPECT_TRUE(ids.count(n["body_id"].get<int>()));
      ++with_body;
    }
  EXPECT_EQ(with_body, 2 + 2 + 6);  // every furniture and object node
}

TEST_F(Cli3D, Scene3DIsDeterministicAcrossRuns) {
  const std::string flags = "scene3d --seed 11 --count 2 --furniture table --width 64 --height 48 --hfov 100 --out ";
  ASSERT_EQ(run(flags + (dir_ / "a").string()).code, 0);
  ASSERT_EQ(run(flags + (dir_ / "b").string()).code, 0);
  for (const char* f : {"11/state.json", "11/rgb.png", "11/seg.png", "11/depth.png", "12/graph.json", "12/topdown.png"})
    EXPECT_EQ(read_file(dir_ / "a" / f), read_file(dir_ / "b" / f)) << f;
  const auto state = nlohmann::json::parse(read_file(dir_ / "a" / "12" / "state.json"));
  EXPECT_EQ(state["furniture"], "table");
  EXPECT_EQ(state["camera"]["height"], 48);
  EXPECT_EQ(state["camera"]["hfov_deg"], 100.0);
}

TEST_F(Cli3D, Scene3DBadFlagsAreOneLineErrorsAndWriteNothing) {
  const std::string out = (dir_ / "never").string();
  expect_one_line_error(run("scene3d --furniture sofa --out " + out), "unknown furniture 'sofa'");
  expect_one_line_error(run("scene3d --distractors -1 --out " + out), "--distractors");
  expect_one_line_error(run("scene3d --distractors 1000 --out " + out), "--distractors");
  expect_one_line_error(run("scene3d --width 8 --out " + out), "--width");
  expect_one_line_error(run("scene3d --height 5000 --out " + out), "--height");
  expect_one_line_error(run("scene3d --hfov 180 --out " + out), "--hfov");
  expect_one_line_error(run("scene3d --count 0 --out " + out), "--count");
  expect_one_line_error(run("scene3d --seed x --out " + out), "--seed");
  expect_one_line_error(run("scene3d --frobnicate --out " + out), "frobnicate");
  expect_one_line_error(run("scene3d"), "--out");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli3D, Env3DActionsWriteEveryStepAndTheEpisode) {
  const fs::path out = dir_ / "ep";
  const CliResult r = run("env3d --seed 5 --furniture shelf --actions \"l,f,f,r,c\" --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("step 5: choose"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote 6 steps"), std::string::npos) << r.out;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);  // no temporaries
  for (const char* step : {"step_000", "step_001", "step_002", "step_003", "step_004", "step_005"})
    for (const char* f : {"rgb.png", "depth.png", "seg.png", "graph.json", "graph.png", "topdown.png"})
      EXPECT_TRUE(fs::is_regular_file(out / step / f)) << step << "/" << f;
  EXPECT_FALSE(fs::exists(out / "step_006"));
  EXPECT_TRUE(fs::is_regular_file(out / "state.json"));

  const auto ep = nlohmann::json::parse(read_file(out / "episode.json"));
  EXPECT_EQ(ep["seed"], 5);
  EXPECT_EQ(ep["furniture"], "shelf");
  EXPECT_EQ(ep["actions"], nlohmann::json::parse(
                               R"(["turn_left", "move_forward", "move_forward", "turn_right", "choose"])"));
  ASSERT_EQ(ep["rewards"].size(), 5u);
  EXPECT_EQ(ep["episode_steps"], 5);
  EXPECT_TRUE(ep["done"].get<bool>());
  EXPECT_FALSE(ep["truncated"].get<bool>());
  EXPECT_FALSE(ep["success"].get<bool>());  // 0.5 m out, nothing within reach
  EXPECT_EQ(ep["rewards"][4].get<double>(), -5.01);
  EXPECT_EQ(ep["spl"].get<double>(), 0.0);
  EXPECT_NEAR(ep["path_length"].get<double>(), 0.5, 1e-3);
  EXPECT_GT(ep["shortest_path"].get<double>(), 0.5);
  EXPECT_EQ(ep["steps"].size(), 5u);

  // Depth is 16-bit millimetres with 0 exactly where nothing was drawn.
  const cv::Mat seg = cv::imread((out / "step_002" / "seg.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat depth = cv::imread((out / "step_002" / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_EQ(seg.type(), CV_16UC1);
  int nothing = 0;
  for (int y = 0; y < seg.rows; ++y)
    for (int x = 0; x < seg.cols; ++x) {
      EXPECT_EQ(depth.at<uint16_t>(y, x) == 0, seg.at<uint16_t>(y, x) == 0) << y << "," << x;
      nothing += seg.at<uint16_t>(y, x) == 0;
    }
  EXPECT_GT(nothing, 0);
  // The partial graph holds the room and only bodies it has seen.
  const auto g = nlohmann::json::parse(read_file(out / "step_000" / "graph.json"));
  ASSERT_GE(g["nodes"].size(), 1u);
  EXPECT_EQ(g["nodes"][0]["type"], "room");
}

TEST_F(Cli3D, Env3DInteractiveReadsCommandsFromStdin) {
  write_file_atomic(dir_ / "keys", std::string("w\na\nx\nq\n"));
  const fs::path out = dir_ / "ep";
  const CliResult r = run("env3d --seed 2 --interactive --out " + out.string() + " < " + (dir_ / "keys").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("step 1: move_forward"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step 2: turn_left"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown command 'x'"), std::string::npos) << r.out;
  const auto ep = nlohmann::json::parse(read_file(out / "episode.json"));
  EXPECT_EQ(ep["actions"], nlohmann::json::parse(R"(["move_forward", "turn_left"])"));
  EXPECT_FALSE(ep["done"].get<bool>());  // quit before choosing
  EXPECT_TRUE(fs::is_directory(out / "step_002"));
}

TEST_F(Cli3D, Env3DOracleSucceeds) {
  const fs::path out = dir_ / "ep";
  const CliResult r = run("env3d --seed 100 --oracle --width 64 --height 64 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("done: SUCCESS"), std::string::npos) << r.out;
  const auto ep = nlohmann::json::parse(read_file(out / "episode.json"));
  EXPECT_TRUE(ep["success"].get<bool>());
  EXPECT_GT(ep["spl"].get<double>(), 0.3);
}

TEST_F(Cli3D, EvalScriptedPoliciesGiveTheCeilingAndTheFloor) {
  const std::string task = " --episodes 24 --seed 2 task=3d width=64 height=64 furniture=cabinet distractors=10";
  const CliResult o = run("eval --policy oracle" + task);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto oj = nlohmann::json::parse(o.out);
  EXPECT_EQ(oj["episodes"], 24);
  EXPECT_EQ(oj["furniture"], "cabinet");
  EXPECT_EQ(oj["distractors"], 10);
  EXPECT_EQ(oj["width"], 64);
  EXPECT_EQ(oj["success_rate"], 1.0) << o.out;
  EXPECT_EQ(oj["outcomes"]["target"], 24);
  EXPECT_TRUE(oj["failures"].empty());
  EXPECT_GT(oj["spl"].get<double>(), 0.5);
  EXPECT_FALSE(oj.contains("goal_room_entered")) << "one room: no room counts";
  EXPECT_GE(oj["unsolvable_redraws"].get<int>(), 0);
  EXPECT_LE(oj["unsolvable_redraws"].get<int>(), oj["scene_redraws"].get<int>());
  // The same episodes, on one thread: the same numbers.
  const CliResult o1 = run("eval --policy oracle --threads 1" + task);
  ASSERT_EQ(o1.code, 0) << o1.err;
  EXPECT_EQ(o1.out, o.out);

  const CliResult r = run("eval --policy random" + task);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rj = nlohmann::json::parse(r.out);
  EXPECT_LT(rj["success_rate"].get<double>(), 0.5);
  int ended = 0;
  for (const auto& [k, v] : rj["outcomes"].items()) ended += v.get<int>();
  EXPECT_EQ(ended, 24);
  EXPECT_EQ(rj["failures"].size(), static_cast<size_t>(24 - rj["outcomes"]["target"].get<int>()));
}

TEST_F(Cli3D, EvalScriptedBadInputIsAOneLineError) {
  expect_one_line_error(run("eval --policy genius task=3d"), "--policy must be random or oracle");
  expect_one_line_error(run("eval"), "exactly one of --checkpoint and --policy");
  expect_one_line_error(run("eval --policy oracle --checkpoint x.pt"), "exactly one of");
  expect_one_line_error(run("eval --policy oracle task=2d"), "3d and explore tasks");
  expect_one_line_error(run("eval --policy oracle lr=0.1"), "task keys only");
  expect_one_line_error(run("eval --policy oracle furniture=sofa"), "sofa");
  expect_one_line_error(run("eval --policy oracle --sample"), "--sample");
  expect_one_line_error(run("eval --policy oracle --episodes 0"), "--episodes");
  expect_one_line_error(run("eval --policy oracle --threads -1"), "--threads");
}

// A result that could not be printed (stdout on a full disk) is an error, not exit 0.
TEST_F(Cli3D, EvalWhoseOutputCannotBeWrittenFails) {
  const std::string err = (dir_ / "err").string();
  const std::string cmd = std::string(RELNAV_BIN) + " eval --policy oracle task=3d width=32 height=32 --episodes 1 "
                          ">/dev/full 2>" + err;
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string e = read_file(err);
  EXPECT_EQ(e, "relnav: error: cannot write standard output: No space left on device\n");
}

TEST_F(Cli3D, Env3DBadInputIsAOneLineErrorAndWritesNothing) {
  const std::string out = (dir_ / "never").string();
  expect_one_line_error(run("env3d --actions \"f,x\" --out " + out), "unknown action 'x'");
  expect_one_line_error(run("env3d --actions \"\" --out " + out), "no actions");
  expect_one_line_error(run("env3d --actions f --interactive --out " + out), "exactly one of");
  expect_one_line_error(run("env3d --out " + out), "exactly one of");
  expect_one_line_error(run("env3d --actions f --distractors 99 --out " + out), "--distractors");
  expect_one_line_error(run("env3d --actions f --furniture sofa --out " + out), "unknown furniture 'sofa'");
  expect_one_line_error(run("env3d --actions f --max-steps 0 --out " + out), "--max-steps");
  expect_one_line_error(run("env3d --actions f --frobnicate --out " + out), "frobnicate");
  expect_one_line_error(run("env3d --actions f"), "--out");
  // Actions past the episode's end fail after simulating: nothing stays behind.
  expect_one_line_error(run("env3d --actions \"c,f\" --out " + out), "episode ended after action 1 of 2");
  EXPECT_FALSE(fs::exists(out));
  // A folder that is not an env3d episode is never replaced.
  fs::create_directories(dir_ / "mine");
  write_file_atomic(dir_ / "mine" / "notes.txt", std::string("keep"));
  expect_one_line_error(run("env3d --actions f --out " + (dir_ / "mine").string()), "refusing to replace");
  EXPECT_EQ(read_file(dir_ / "mine" / "notes.txt"), "keep");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);  // only mine/
}

}  // namespace
}  // namespace relnav
