#include "sim/render_2d.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace relnav {

namespace {
constexpr int kShift = 4;  // OpenCV fixed-point bits
constexpr float kScale = 1 << kShift;

int fx(float v) { return static_cast<int>(std::lround(v * kScale)); }
cv::Scalar colour(int category) {
  const auto c = category_colour_2d(category);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}
bool is_convex(int category) { return category != kCatStar && category != kCatCross; }
}  // namespace

void render_scene_2d(const Scene2D& scene, ImageU8* out) {
  out->resize(scene.height, scene.width, 3);
  cv::Mat img(scene.height, scene.width, CV_8UC3, out->data.data());
  img.setTo(cv::Scalar(kBackground2D[0], kBackground2D[1], kBackground2D[2]));
  thread_local std::vector<std::array<float, 2>> outline;
  thread_local std::vector<cv::Point> pts;
  for (const Shape2D& s : scene.shapes) {
    const cv::Scalar c = colour(s.category);
    if (s.category == kCatRectangle) {
      cv::rectangle(img, cv::Point(fx(s.box.x0), fx(s.box.y0)), cv::Point(fx(s.box.x1), fx(s.box.y1)),
                    c, cv::FILLED, cv::LINE_AA, kShift);
    } else if (s.category == kCatCircle) {
      cv::circle(img, cv::Point(fx(s.cx), fx(s.cy)), fx(s.radius), c, cv::FILLED, cv::LINE_AA, kShift);
    } else {
      dummy_polygon(s, &outline);
      pts.resize(outline.size());
      for (size_t i = 0; i < outline.size(); ++i) pts[i] = {fx(outline[i][0]), fx(outline[i][1])};
      if (is_convex(s.category)) {
        cv::fillConvexPoly(img, pts.data(), static_cast<int>(pts.size()), c, cv::LINE_AA, kShift);
      } else {
        const cv::Point* poly = pts.data();
        const int n = static_cast<int>(pts.size());
        cv::fillPoly(img, &poly, &n, 1, c, cv::LINE_AA, kShift);
      }
    }
  }
}

}  // namespace relnav
