// relnav record: the video reads back with the expected frames and size.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tests/cli/cli_test_util.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

TEST_F(CliTest, RecordWritesAnH264VideoWithOneFrameSetPerEpisodeState) {
  const fs::path video = dir_ / "oracle.mp4";
  const CliResult r = run("record --policy oracle --episodes 3 --fps 10 --hold 0.5 --distractors 0:20 --seed 2 "
                          "--frames-dir " + (dir_ / "frames").string() + " --out " + video.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 3 episodes (3 successes), 30 frames of 760x330"), std::string::npos) << r.out;
  cv::VideoCapture cap(video.string());
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 760);
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)), 330);
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) ++frames;
  EXPECT_EQ(frames, 30);  // 3 episodes x (before + after) x 5 frames
  const double fourcc = cap.get(cv::CAP_PROP_FOURCC);
  const int cc = static_cast<int>(fourcc);
  const std::string codec{static_cast<char>(cc & 255), static_cast<char>((cc >> 8) & 255),
                          static_cast<char>((cc >> 16) & 255), static_cast<char>((cc >> 24) & 255)};
  EXPECT_TRUE(codec == "avc1" || codec == "h264" || codec == "H264") << codec;
  // The PNG frames are the video's frames before compression.
  const cv::Mat last = cv::imread((dir_ / "frames" / "frame_00029.png").string());
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(last.cols, 760);
  EXPECT_FALSE(fs::exists(dir_ / "frames" / "frame_00030.png"));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
}

TEST_F(CliTest, RecordPlaysACheckpointAndShowsItsAttention) {
  const fs::path runp = dir_ / "run";
  ASSERT_EQ(run("train --model sg_td --distractors 0:5 --steps 64 --out " + runp.string() + " num_envs=8 threads=1").code, 0);
  const CliResult r = run("record --checkpoint " + (runp / "checkpoint.pt").string() + " --episodes 2 --hold 0.2 --out " +
                          (dir_ / "td.mp4").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 2 episodes"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "td.mp4"));
  // Sampled actions come from the episode's seed: two recordings are the same frames.
  for (const char* name : {"s1", "s2"})
    ASSERT_EQ(run("record --sample --checkpoint " + (runp / "checkpoint.pt").string() + " --episodes 4 --hold 0.1 " +
                  "--frames-dir " + (dir_ / name).string() + " --out " + (dir_ / name).string() + ".mp4")
                  .code,
              0);
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "s1")) {
    EXPECT_EQ(read_file(e.path()), read_file(dir_ / "s2" / e.path().filename())) << e.path();
    frames += e.path().extension() == ".png";
  }
  EXPECT_EQ(frames, 8);
  expect_one_line_error(run("record --task 3d --checkpoint " + (runp / "checkpoint.pt").string() + " --out " +
                            (dir_ / "v.mp4").string()),
                        "trained on the 2d task, not --task 3d");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
}

TEST_F(CliTest, RecordRefusesBadInputInOneLine) {
  const std::string out = " --out " + (dir_ / "v.mp4").string();
  expect_one_line_error(run("record" + out), "exactly one of --checkpoint and --policy");
  expect_one_line_error(run("record --policy greedy" + out), "random or oracle");
  expect_one_line_error(run("record --policy random --fps 0" + out), "--fps");
  expect_one_line_error(run("record --policy oracle --sample" + out), "--sample applies to a checkpoint's policy");
  expect_one_line_error(run("record --policy random --task 5d" + out), "unknown task '5d'");
  expect_one_line_error(run("record --policy random --out " + (dir_ / "v.avi").string()), ".mp4");
  expect_one_line_error(run("record --checkpoint " + (dir_ / "none.pt").string() + out), "no such file");
  expect_one_line_error(run("record --policy random --furniture shelf" + out), "--furniture applies to --task 3d");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
}

// Past a file-size limit (as on a full disk) the encoder's writes fail
// silently: the video is read back before it is published, and a failure
// leaves the earlier video and frames exactly as they were.
TEST_F(CliTest, RecordPastAFileSizeLimitFailsInOneLineAndKeepsTheEarlierVideo) {
  auto args = [&](int episodes) {
    return "record --policy oracle --episodes " + std::to_string(episodes) +
           " --fps 10 --distractors 0:20 --seed 2 --out " + (dir_ / "v.mp4").string();
  };
  const std::string frames = " --frames-dir " + (dir_ / "frames").string();
  expect_one_line_error(run(args(3), "ulimit -f 16; "), "reads back 0 of 60 frames");
  EXPECT_TRUE(fs::is_empty(dir_));
  expect_one_line_error(run(args(3) + frames, "ulimit -f 16; "), "cannot write");
  EXPECT_TRUE(fs::is_empty(dir_));

  ASSERT_EQ(run(args(3) + frames).code, 0);
  const auto before = snapshot(dir_);
  ASSERT_EQ(before.count("frames/frame_00059.png"), 1u);
  expect_one_line_error(run(args(4) + frames, "ulimit -f 16; "), "cannot write");
  expect_one_line_error(run(args(4), "ulimit -f 16; "), "reads back 0 of 80 frames");
  EXPECT_EQ(snapshot(dir_), before);  // no temporaries left either

  // A rerun replaces the frames whole: none of the longer recording's stay.
  ASSERT_EQ(run(args(1) + frames).code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "frames" / "frame_00019.png"));
  EXPECT_FALSE(fs::exists(dir_ / "frames" / "frame_00020.png"));
}

TEST_F(CliTest, RecordRefusesAFramesFolderHoldingOtherFiles) {
  const std::string args = "record --policy oracle --episodes 1 --out " + (dir_ / "v.mp4").string();
  fs::create_directories(dir_ / "mine");
  write_file_atomic(dir_ / "mine" / "notes.txt", std::string("keep me\n"));
  expect_one_line_error(run(args + " --frames-dir " + (dir_ / "mine").string()), "holds notes.txt, not a frame PNG");
  EXPECT_EQ(read_file(dir_ / "mine" / "notes.txt"), "keep me\n");
  expect_one_line_error(run(args + " --frames-dir ."), "must name a folder of its own");
  write_file_atomic(dir_ / "file", std::string("x"));
  expect_one_line_error(run(args + " --frames-dir " + (dir_ / "file").string()), "is not a directory");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  ASSERT_EQ(run(args + " --frames-dir " + (dir_ / "new/").string()).code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "new" / "frame_00009.png"));
}

// The episode lengths from record's summary line ("steps 7,12").
std::vector<int> episode_lengths(const std::string& out) {
  std::smatch m;
  std::vector<int> lengths;
  if (!std::regex_search(out, m, std::regex("steps ([0-9,]+)\\)"))) return lengths;
  const std::string list = m[1];
  size_t start = 0;
  while (start < list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    lengths.push_back(std::stoi(list.substr(start, comma - start)));
    start = comma + 1;
  }
  return lengths;
}

int video_frames(const fs::path& video, int* width, int* height) {
  cv::VideoCapture cap(video.string());
  if (!cap.isOpened()) return -1;
  *width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  *height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) ++frames;
  return frames;
}

// Small, short 3D episodes keep these fast (and bearable under ASan).
const std::string kSmall3D = " --width 64 --height 64 --distractors 1 --fps 10 --hold 0.2";

TEST_F(CliTest, Record3DWritesAFramePerStepWithTheFirstAndLastHeld) {
  const fs::path video = dir_ / "oracle3d.mp4", frames = dir_ / "frames";
  const CliResult r = run("record --task 3d --policy oracle --episodes 1 --seed 4 --max-steps 14" + kSmall3D +
                          " --frames-dir " + frames.string() + " --out " + video.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<int> lengths = episode_lengths(r.out);
  ASSERT_EQ(lengths.size(), 1u) << r.out;
  EXPECT_GE(lengths[0], 1);
  EXPECT_LE(lengths[0], 14);
  // hold 0.2 s at 10 fps = 2 frames for the first and the last view, one per step between.
  const int expected = 2 + (lengths[0] - 1) + 2;
  EXPECT_NE(r.out.find(std::to_string(expected) + " frames of 1192x602"), std::string::npos) << r.out;
  int w = 0, h = 0;
  EXPECT_EQ(video_frames(video, &w, &h), expected);
  EXPECT_EQ(w, 1192);
  EXPECT_EQ(h, 602);
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(frames)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, expected);
  auto frame = [&](int i) {
    const std::string n = std::to_string(i);
    return cv::imread((frames / ("frame_" + std::string(5 - n.size(), '0') + n + ".png")).string());
  };
  // The last frame's top-down map (right of the views) shows the path, drawn in orange.
  const cv::Mat last = frame(expected - 1);
  ASSERT_EQ(last.rows, 602);
  cv::Mat orange;
  cv::inRange(last(cv::Rect(8 + 256 + 8, 30, 424, 424)), cv::Scalar(0, 130, 240), cv::Scalar(20, 150, 255), orange);
  EXPECT_GT(cv::countNonZero(orange), 10) << "no path on the map";
  // At the start the view shows nothing above the walls: black in the RGB
  // view, and black at exactly those pixels of the depth colour map (below
  // the panels' captions).
  const cv::Mat first = frame(0);
  ASSERT_EQ(first.rows, 602);
  cv::Mat rgb_black, depth_black, differ;
  cv::inRange(first(cv::Rect(8, 30 + 24, 256, 232)), cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), rgb_black);
  cv::inRange(first(cv::Rect(8, 30 + 256 + 8 + 24, 256, 232)), cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), depth_black);
  EXPECT_GT(cv::countNonZero(depth_black), 0);
  EXPECT_LT(cv::countNonZero(depth_black), 256 * 232 / 2);
  cv::bitwise_xor(rgb_black, depth_black, differ);
  EXPECT_EQ(cv::countNonZero(differ), 0);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
}

TEST_F(CliTest, Record3DRandomPolicyIsDeterministic) {
  const std::string args = "record --task 3d --policy random --episodes 2 --seed 1 --max-steps 6" + kSmall3D;
  const CliResult a = run(args + " --out " + (dir_ / "a.mp4").string());
  ASSERT_EQ(a.code, 0) << a.err;
  const CliResult b = run(args + " --out " + (dir_ / "b.mp4").string());
  ASSERT_EQ(b.code, 0) << b.err;
  const std::vector<int> lengths = episode_lengths(a.out);
  ASSERT_EQ(lengths.size(), 2u) << a.out;
  EXPECT_EQ(lengths, episode_lengths(b.out));
  EXPECT_EQ(a.out.substr(0, a.out.find(" -> ")), b.out.substr(0, b.out.find(" -> ")));
  int expected = 0;
  for (int l : lengths) expected += 2 + (l - 1) + 2;
  int w = 0, h = 0;
  EXPECT_EQ(video_frames(dir_ / "a.mp4", &w, &h), expected);
  EXPECT_GE(h, 256);
}

class Record3DCli : public CliTest {
 protected:
  // Two updates of sg_td on the 3D task at 64 x 64: a checkpoint to play.
  void train_tiny_3d(const fs::path& out, const std::string& extra = "") {
    const CliResult r = run("train --task 3d --model sg_td --steps 8 --seed 1 --out " + out.string() +
                            " num_envs=2 num_steps=4 num_minibatches=2 update_epochs=1 max_episode_steps=4 "
                            "width=64 height=64 threads=1" + extra);
    ASSERT_EQ(r.code, 0) << r.err;
  }
};

TEST_F(Record3DCli, PlaysA3DCheckpointAndRefusesTheOtherTask) {
  const fs::path runp = dir_ / "run3d";
  ASSERT_NO_FATAL_FAILURE(train_tiny_3d(runp));
  const std::string ck = (runp / "checkpoint.pt").string();
  const CliResult r = run("record --task 3d --checkpoint " + ck + " --episodes 1 --max-steps 4 --fps 10 --hold 0.1 --out " +
                          (dir_ / "ck.mp4").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 1 episodes"), std::string::npos) << r.out;
  const std::vector<int> lengths = episode_lengths(r.out);
  ASSERT_EQ(lengths.size(), 1u) << r.out;
  int w = 0, h = 0;
  EXPECT_EQ(video_frames(dir_ / "ck.mp4", &w, &h), 1 + (lengths[0] - 1) + 1);
  const std::string out = " --out " + (dir_ / "v.mp4").string();
  expect_one_line_error(run("record --checkpoint " + ck + out), "trained on the 3d task");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
}

// A checkpoint trained with the curriculum start (every episode) still plays
// the standard start: its first view is the random policy's on that episode.
TEST_F(Record3DCli, FromACheckpointPlaysTheStandardStart) {
  // The run trains from the 3D defaults (4 distractors); the random policy plays that scene too.
  const fs::path runp = dir_ / "cur3d";
  ASSERT_NO_FATAL_FAILURE(train_tiny_3d(runp, " curriculum_start_prob=1"));
  auto first_view = [&](const std::string& policy, const std::string& name) {
    const fs::path frames = dir_ / name;
    const CliResult r = run("record --task 3d " + policy + " --episodes 1 --seed 3 --max-steps 2 --fps 10 --hold 0.1"
                            " --frames-dir " + frames.string() + " --out " + (dir_ / (name + ".mp4")).string());
    EXPECT_EQ(r.code, 0) << r.err;
    const cv::Mat f = cv::imread((frames / "frame_00000.png").string());
    return f.empty() ? f : cv::Mat(f(cv::Rect(8, 30 + 24, 256, 232))).clone();
  };
  const cv::Mat trained = first_view("--checkpoint " + (runp / "checkpoint.pt").string(), "ck");
  const cv::Mat random = first_view("--policy random --width 64 --height 64 --distractors 4", "rnd");
  ASSERT_FALSE(trained.empty());
  ASSERT_FALSE(random.empty());
  cv::Mat diff;
  cv::absdiff(trained, random, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
}

TEST_F(CliTest, Record3DRefusesBadFlagsInOneLineAndWritesNothing) {
  const std::string rest = " --frames-dir " + (dir_ / "frames").string() + " --out " + (dir_ / "v.mp4").string();
  const std::string r3 = "record --task 3d --policy oracle";
  expect_one_line_error(run(r3 + " --furniture sofa" + rest), "unknown furniture 'sofa'");
  expect_one_line_error(run(r3 + " --distractors 1:3" + rest), "one count N");
  expect_one_line_error(run(r3 + " --width 8" + rest), "--width must be in [16, 4096]");
  expect_one_line_error(run(r3 + " --max-steps 0" + rest), "--max-steps must be at least 1");
  expect_one_line_error(run(r3 + " --dummy-types 2" + rest), "--dummy-types applies to --task 2d");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  EXPECT_FALSE(fs::exists(dir_ / "frames"));
}

}  // namespace
}  // namespace relnav
