// The exploratory task's commands (scene3d, env3d, eval, record with
// --task explore), run as a user would.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/base/file_io.h"
#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using CliExplore = CliTest;

// The index of the room whose bounds hold (x, y), or -1.
int room_holding(const json& rooms, double x, double y) {
  for (size_t i = 0; i < rooms.size(); ++i) {
    const json& r = rooms[i];
    if (x >= r["min"][0].get<double>() && x <= r["max"][0].get<double>() && y >= r["min"][1].get<double>() &&
        y <= r["max"][1].get<double>())
      return static_cast<int>(i);
  }
  return -1;
}

const json& body(const json& state, int id) {
  for (const json& b : state["bodies"])
    if (b["id"] == id) return b;
  throw std::logic_error("no body " + std::to_string(id));
}

TEST_F(CliExplore, Scene3DWritesTheHomeItsRoomsAndTheStartOutsideTheTargetsRoom) {
  const fs::path out = dir_ / "homes";
  const CliResult r = run("scene3d --task explore --seed 5 --count 2 --rooms 5 --width 64 --height 64 --out " +
                          out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("5 rooms"), std::string::npos) << r.out;
  for (const char* seed : {"5", "6"}) {
    const fs::path ep = out / seed;
    for (const char* f : {"rgb.png", "depth.png", "seg.png", "graph.json", "graph.png", "topdown.png", "state.json"})
      EXPECT_TRUE(fs::is_regular_file(ep / f)) << ep / f;
    const json state = json::parse(read_file(ep / "state.json"));
    const json& rooms = state["rooms"];
    ASSERT_EQ(rooms.size(), 5u);
    EXPECT_GE(state["doors"].size(), 4u);  // a spanning tree at least
    for (const json& d : state["doors"]) EXPECT_LT(d["rooms"][0].get<int>(), d["rooms"][1].get<int>());
    const int start = state["start_room"], target = state["target_room"];
    EXPECT_NE(start, target);
    const json& agent = state["agent"]["position"];
    EXPECT_EQ(room_holding(rooms, agent[0], agent[1]), start);
    const json& t = body(state, state["target_id"]);
    EXPECT_EQ(room_holding(rooms, 0.5 * (t["aabb_min"][0].get<double>() + t["aabb_max"][0].get<double>()),
                           0.5 * (t["aabb_min"][1].get<double>() + t["aabb_max"][1].get<double>())),
              target);
    EXPECT_EQ(state["goal"]["room_category"], rooms[static_cast<size_t>(target)]["type"]);
    EXPECT_NE(state["goal"]["text"].get<std::string>().find(" in "), std::string::npos);
    const cv::Mat map = cv::imread((ep / "topdown.png").string());
    EXPECT_EQ(map.cols, 512);
    // The first graph holds the start room, not every room.
    const json graph = json::parse(read_file(ep / "graph.json"));
    int room_nodes = 0;
    for (const json& n : graph["nodes"]) room_nodes += n["type"] == "room";
    EXPECT_GE(room_nodes, 1);
    EXPECT_LT(room_nodes, 5);
  }
  // Same seed, same files.
  ASSERT_EQ(run("scene3d --task explore --seed 5 --count 2 --rooms 5 --width 64 --height 64 --out " +
                (dir_ / "again").string())
                .code,
            0);
  for (const char* f : {"5/state.json", "5/rgb.png", "5/topdown.png", "6/graph.json", "6/depth.png"})
    EXPECT_EQ(read_file(out / f), read_file(dir_ / "again" / f)) << f;
}

TEST_F(CliExplore, Env3DOracleFindsTheTargetInAnotherRoom) {
  const fs::path out = dir_ / "ep";
  const CliResult r = run("env3d --task explore --seed 3 --oracle --width 64 --height 64 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("done: SUCCESS"), std::string::npos) << r.out;
  const json ep = json::parse(read_file(out / "episode.json"));
  EXPECT_TRUE(ep["success"].get<bool>());
  EXPECT_EQ(ep["max_episode_steps"], 500);
  EXPECT_NE(ep["start_room"], ep["target_room"]);
  EXPECT_TRUE(ep["goal"].contains("room"));
  EXPECT_GT(ep["episode_steps"].get<int>(), 5);
  EXPECT_TRUE(fs::is_regular_file(out / "step_000" / "topdown.png"));
  const json state = json::parse(read_file(out / "state.json"));
  EXPECT_EQ(state["start_room"], ep["start_room"]);
}

TEST_F(CliExplore, EvalScriptedPoliciesPlayHomes) {
  const std::string task = " --task explore --episodes 8 --seed 4 width=64 height=64 rooms=4:5";
  const CliResult o = run("eval --policy oracle" + task);
  ASSERT_EQ(o.code, 0) << o.err;
  const json oj = json::parse(o.out);
  EXPECT_EQ(oj["task"], "explore");
  EXPECT_EQ(oj["rooms"], "4:5");
  EXPECT_EQ(oj["distractors"], 0);  // the task's default outside training
  EXPECT_EQ(oj["success_rate"], 1.0) << o.out;
  EXPECT_GT(oj["spl"].get<double>(), 0.5);
  EXPECT_EQ(oj["goal_room_entered"], 8) << o.out;  // each starts outside the goal's room
  EXPECT_GE(oj["rooms_entered"].get<double>(), 2.0);
  const CliResult r = run("eval --policy random" + task + " distractors=8");
  ASSERT_EQ(r.code, 0) << r.err;
  const json rj = json::parse(r.out);
  EXPECT_EQ(rj["distractors"], 8);
  EXPECT_LT(rj["success_rate"].get<double>(), 0.5);
  EXPECT_LT(rj["goal_room_entered"].get<int>(), 8) << r.out;
  EXPECT_GE(rj["rooms_entered"].get<double>(), 1.0);
  EXPECT_LT(rj["rooms_entered"].get<double>(), oj["rooms_entered"].get<double>());
}

TEST_F(CliExplore, RecordPlaysTheOracleThroughAHome) {
  const fs::path video = dir_ / "home.mp4";
  const CliResult r = run("record --task explore --policy oracle --episodes 1 --seed 2 --rooms 4 --width 64 "
                          "--height 64 --out " + video.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1 successes"), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(video), 10000u);
}

TEST_F(CliExplore, BadFlagsAreOneLineErrorsAndWriteNothing) {
  const std::string out = (dir_ / "never").string();
  expect_one_line_error(run("scene3d --task explore --rooms 1 --out " + out), "--rooms: '1': a home has 2 to 12 rooms");
  expect_one_line_error(run("scene3d --task explore --rooms 6:3 --out " + out), "--rooms: '6:3': MIN > MAX");
  expect_one_line_error(run("scene3d --task explore --rooms x --out " + out), "--rooms: 'x'");
  expect_one_line_error(run("scene3d --rooms 4 --out " + out), "--rooms applies to --task explore only");
  expect_one_line_error(run("scene3d --task 4d --out " + out), "--task: unknown task '4d'");
  expect_one_line_error(run("scene3d --task explore --distractors 61 --out " + out), "--distractors must be in [0, 60]");
  expect_one_line_error(run("env3d --task explore --oracle --rooms 13 --out " + out), "--rooms");
  expect_one_line_error(run("env3d --task explore --oracle --max-steps 0 --out " + out), "--max-steps");
  expect_one_line_error(run("eval --policy oracle --task 2d"), "3d and explore");
  expect_one_line_error(run("eval --policy oracle --task explore rooms=0"), "config key 'rooms'");
  expect_one_line_error(run("eval --policy oracle --task explore distractors=2:5"), "one count");
  expect_one_line_error(run("eval --checkpoint x.pt --task explore"), "--task goes with --policy");
  expect_one_line_error(run("record --task explore --policy oracle --rooms 20 --out " + out + ".mp4"), "--rooms");
  expect_one_line_error(run("record --task 3d --policy oracle --rooms 4 --out " + out + ".mp4"),
                        "--rooms applies to --task explore only");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".mp4"));
}

}  // namespace
}  // namespace relnav
