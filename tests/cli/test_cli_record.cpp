// relnav record: the video reads back with the expected frames and size.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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
}

TEST_F(CliTest, RecordRefusesBadInputInOneLine) {
  const std::string out = " --out " + (dir_ / "v.mp4").string();
  expect_one_line_error(run("record" + out), "exactly one of --checkpoint and --policy");
  expect_one_line_error(run("record --policy greedy" + out), "random or oracle");
  expect_one_line_error(run("record --policy random --fps 0" + out), "--fps");
  expect_one_line_error(run("record --policy random --task 5d" + out), "unknown task '5d'");
  expect_one_line_error(run("record --policy random --out " + (dir_ / "v.avi").string()), ".mp4");
  expect_one_line_error(run("record --checkpoint " + (dir_ / "none.pt").string() + out), "no such file");
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
}

}  // namespace
}  // namespace relnav
