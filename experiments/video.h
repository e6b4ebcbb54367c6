// The video compositor: panels (views, depth colour maps, graph pictures,
// captions) and an all-or-nothing H.264 MP4 sink.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "graph/scene_graph.h"
#include "sim/env/image.h"
#include "sim/io/file_io.h"

namespace relnav::experiments {

// An RGB image as an OpenCV BGR matrix.
cv::Mat to_bgr(const ImageU8& img);

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, cv::Scalar colour = {20, 20, 20});

// A caption in the top-left corner of a panel, white on dark so it reads on any picture.
void caption(cv::Mat& panel, const std::string& s);

// `img` scaled to fit w x h, centred on `bg`: nearest neighbour when
// enlarging (the pixels the agent saw stay visible), area when shrinking.
cv::Mat fit(const cv::Mat& img, int w, int h, cv::Scalar bg);

// The graph picture, scaled to fit its panel and centred on white.
cv::Mat graph_panel(const SceneGraph& g, const Vocabulary& vocab, const std::vector<float>& weights, int w, int h,
                    double dpi = 72);

// Depth (metres) as TURBO colours over [0, max_m], blue near, red far; black
// where nothing was drawn (+inf or 0), so "no return" never reads as "far".
cv::Mat depth_colour(const ImageF32& depth, float max_m);

// The video at a temporary path beside `out` (renamed into place by commit(),
// removed when destroyed uncommitted), and optionally every frame as a PNG.
class VideoSink {
 public:
  VideoSink(const std::filesystem::path& out, const std::string& frames_dir, double fps, cv::Size size)
      : out_(out), frames_dir_(frames_dir), size_(size) {
    ensure_writable_dir(out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path());
    if (!frames_dir_.empty()) ensure_writable_dir(frames_dir_);
    // The container follows the file name, so the temporary keeps ".mp4".
    tmp_ = out.parent_path() / ("." + out.stem().string() + ".tmp.mp4");
    video_.open(tmp_.string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size);
    if (!video_.isOpened()) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
      throw std::runtime_error("cannot write H.264 MP4 " + out.string() +
                               ": OpenCV's video backend has no avc1 encoder (install FFmpeg with libx264 or openh264)");
    }
  }
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  ~VideoSink() {
    if (committed_) return;
    video_.release();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }

  void emit(const cv::Mat& f, int times = 1) {
    if (f.size() != size_ || f.type() != CV_8UC3) throw std::logic_error("record: frame of the wrong size");
    for (int i = 0; i < times; ++i) {
      video_.write(f);
      if (!frames_dir_.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.png", frames_);
        std::vector<uint8_t> png;
        cv::imencode(".png", f, png);
        write_file_atomic(std::filesystem::path(frames_dir_) / name, png);
      }
      ++frames_;
    }
  }

  void commit() {
    video_.release();
    std::error_code ec;
    std::filesystem::rename(tmp_, out_, ec);
    if (ec) throw std::runtime_error("cannot write " + out_.string() + ": " + ec.message());
    committed_ = true;
  }

  int frames() const { return frames_; }

 private:
  std::filesystem::path out_, tmp_;
  std::string frames_dir_;
  cv::Size size_;
  cv::VideoWriter video_;
  int frames_ = 0;
  bool committed_ = false;
};

}  // namespace relnav::experiments
