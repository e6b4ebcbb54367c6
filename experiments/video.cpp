#include "experiments/video.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/io/file_io.h"
#include "sim/io/graph_picture.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

cv::Mat to_bgr(const ImageU8& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, cv::Scalar colour) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

// A caption in the top-left corner of a panel, white on dark so it reads on any picture.
void caption(cv::Mat& panel, const std::string& s) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
  cv::rectangle(panel, cv::Rect(0, 0, sz.width + 8, sz.height + base + 6), cv::Scalar(40, 40, 40), cv::FILLED);
  text(panel, s, {4, sz.height + 3}, 0.45, {255, 255, 255});
}

// `img` scaled to fit w x h, centred on `bg`: nearest neighbour when
// enlarging (the pixels the agent saw stay visible), area when shrinking.
cv::Mat fit(const cv::Mat& img, int w, int h, cv::Scalar bg) {
  cv::Mat panel(h, w, CV_8UC3, bg);
  if (img.empty()) return panel;
  const double s = std::min(static_cast<double>(w) / img.cols, static_cast<double>(h) / img.rows);
  cv::Mat scaled;
  cv::resize(img, scaled, {std::max(1, static_cast<int>(img.cols * s)), std::max(1, static_cast<int>(img.rows * s))},
             0, 0, s >= 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
  scaled.copyTo(panel(cv::Rect((w - scaled.cols) / 2, (h - scaled.rows) / 2, scaled.cols, scaled.rows)));
  return panel;
}

// The graph picture, scaled to fit its panel and centred on white.
cv::Mat graph_panel(const SceneGraph& g, const Vocabulary& vocab, const std::vector<float>& weights, int w, int h,
                    double dpi) {
  GraphPictureOptions opt;
  opt.dpi = dpi;
  opt.show_contains = g.num_nodes() <= 12;  // containment edges swamp big graphs
  if (!weights.empty()) {
    const auto [lo, hi] = std::minmax_element(weights.begin(), weights.end());
    for (float x : weights) opt.node_fill.push_back(attention_colour(*hi > *lo ? (x - *lo) / (*hi - *lo) : 0.5f));
  }
  const std::vector<uint8_t> png = render_graph_png(g, vocab, opt);
  const cv::Mat pic = cv::imdecode(png, cv::IMREAD_COLOR);
  cv::Mat panel(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  if (pic.empty()) return panel;
  const double s = std::min({1.0, static_cast<double>(w) / pic.cols, static_cast<double>(h) / pic.rows});
  cv::Mat scaled;
  cv::resize(pic, scaled, {}, s, s, cv::INTER_AREA);
  scaled.copyTo(panel(cv::Rect((w - scaled.cols) / 2, (h - scaled.rows) / 2, scaled.cols, scaled.rows)));
  return panel;
}

// Depth (metres) as TURBO colours over [0, max_m], blue near, red far; black
// where nothing was drawn (+inf or 0), so "no return" never reads as "far".
cv::Mat depth_colour(const ImageF32& depth, float max_m) {
  cv::Mat level(depth.height, depth.width, CV_8UC1), hit(depth.height, depth.width, CV_8UC1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float v = depth.data[static_cast<size_t>(y) * depth.width + x];
      const bool ok = std::isfinite(v) && v > 0;
      hit.at<uint8_t>(y, x) = ok ? 255 : 0;
      level.at<uint8_t>(y, x) = ok ? static_cast<uint8_t>(std::lround(std::min(v / max_m, 1.f) * 255)) : 0;
    }
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar(0, 0, 0), hit == 0);
  return bgr;
}

}  // namespace relnav::experiments
