// The video compositor: panels (views, depth colour maps, graph pictures,
// captions) and an all-or-nothing H.264 MP4 sink.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "graph/scene_graph.h"
#include "sim/env/env.h"
#include "sim/env/image.h"
#include "sim/base/file_io.h"
#include "sim/base/folder_lock.h"

namespace relnav::experiments {

// An RGB image as an OpenCV BGR matrix.
cv::Mat to_bgr(const ImageU8& img);

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, cv::Scalar colour = {20, 20, 20});

// A caption in the top-left corner of a panel, white on dark so it reads on any picture.
void caption(cv::Mat& panel, const std::string& s);

// `img` scaled to fit w x h, centred on `bg`: nearest neighbour when
// enlarging (the pixels the agent saw stay visible), area when shrinking.
cv::Mat fit(const cv::Mat& img, int w, int h, cv::Scalar bg);

// A graph small enough to read in a panel: the whole graph when it has at
// most `max_nodes` nodes; else the goal's nodes (its target's and
// reference's categories) and the rooms, then the others that hold any
// attention, most first, up to `max_nodes` in all; the edges among them and
// their weights. What was left out is counted.
struct FocusedGraph {
  SceneGraph graph;
  std::vector<float> weights;  // of the kept nodes; empty when none were given
  int left_out = 0;
  float left_out_weight = 0;   // their share of the weights' sum, 0..1
};
FocusedGraph focus_graph(const SceneGraph& g, const Goal& goal, const std::vector<float>& weights, int max_nodes);

// The graph picture, scaled to fit its panel and centred on white.
cv::Mat graph_panel(const SceneGraph& g, const Vocabulary& vocab, const std::vector<float>& weights, int w, int h,
                    double dpi = 72);

// Depth (metres) as TURBO colours over [0, max_m], blue near, red far; black
// where nothing was drawn (+inf or 0), so "no return" never reads as "far".
cv::Mat depth_colour(const ImageF32& depth, float max_m);

// All or nothing: the video is encoded under a temporary name beside `out`
// and the PNG frames (when `frames_dir` is set) into a staged folder. commit()
// reads the video back (the encoder reports no write errors: a full disk
// leaves a file it cannot read), syncs both and moves them into place;
// destroyed uncommitted, the sink leaves nothing. `frames_dir` must be new,
// empty, or hold only frame PNGs (a previous recording's, replaced whole).
class VideoSink {
 public:
  VideoSink(const std::filesystem::path& out, const std::string& frames_dir, double fps, cv::Size size);
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  ~VideoSink();

  void emit(const cv::Mat& f, int times = 1);
  void commit();
  int frames() const { return frames_; }

 private:
  std::filesystem::path out_, tmp_;
  std::unique_ptr<FileClaim> claim_;  // one recording per --out at a time
  std::unique_ptr<StagedDir> frames_dir_;
  cv::Size size_;
  cv::VideoWriter video_;
  int frames_ = 0;
  bool committed_ = false;
};

}  // namespace relnav::experiments
