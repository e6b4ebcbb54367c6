#include "sim/task2d/render_2d.h"

#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace relnav {

int shape_parts(const Shape2D& s, ConvexPart out[6]) {
  thread_local std::vector<std::array<float, 2>> outline;
  switch (s.category) {
    case kCatRectangle: {
      const std::array<float, 2> q[4] = {{s.box.x0, s.box.y0}, {s.box.x1, s.box.y0},
                                         {s.box.x1, s.box.y1}, {s.box.x0, s.box.y1}};
      out[0] = convex_part(q, 4);
      return 1;
    }
    case kCatCross: {
      // Two full-length bars overlapping in the middle square.
      const float w = kCrossHalfWidth;
      const std::array<float, 2> unit[8] = {{-1, -w}, {1, -w}, {1, w}, {-1, w},   // horizontal bar
                                            {-w, -1}, {w, -1}, {w, 1}, {-w, 1}};  // vertical bar
      std::array<float, 2> bars[8];
      place_unit_points(s, unit, 8, bars);
      out[0] = convex_part(bars, 4);
      out[1] = convex_part(bars + 4, 4);
      return 2;
    }
    case kCatStar: {
      // Inner pentagon plus five tips; each tip runs 30% of its edge length on
      // past the inner vertices so that it overlaps its neighbours (no seam).
      dummy_polygon(s, &outline);
      std::array<float, 2> core[5];
      for (int i = 0; i < 5; ++i) core[i] = outline[static_cast<size_t>(2 * i + 1)];
      out[0] = convex_part(core, 5);
      for (int i = 0; i < 5; ++i) {
        const auto& tip = outline[static_cast<size_t>(2 * i)];
        const auto& l = outline[static_cast<size_t>((2 * i + 9) % 10)];
        const auto& r = outline[static_cast<size_t>(2 * i + 1)];
        constexpr float t = 0.3f;
        const std::array<float, 2> tri[3] = {
            tip,
            {l[0] + t * (l[0] - tip[0]), l[1] + t * (l[1] - tip[1])},
            {r[0] + t * (r[0] - tip[0]), r[1] + t * (r[1] - tip[1])}};
        out[1 + i] = convex_part(tri, 3);
      }
      return 6;
    }
    default:
      dummy_polygon(s, &outline);
      out[0] = convex_part(outline.data(), static_cast<int>(outline.size()));
      return 1;
  }
}

namespace {
void draw_scene(const Scene2D& scene, const std::vector<std::array<uint8_t, 3>>* colours,
                const std::array<uint8_t, 3>& background, ImageSpan<uint8_t> out) {
  fill_background(out, background);
  ConvexPart parts[6];
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape2D& s = scene.shapes[i];
    const auto rgb = colours ? (*colours)[i] : category_colour_2d(s.category);
    if (s.category == kCatCircle) {
      fill_circle(out, s.cx, s.cy, s.radius, rgb);
    } else {
      fill_parts(out, parts, shape_parts(s, parts), rgb);
    }
  }
}
}  // namespace

void render_scene_2d(const Scene2D& scene, ImageU8* out) { render_scene_2d(scene, nullptr, kBackground2D, out); }

void render_scene_2d(const Scene2D& scene, const std::vector<std::array<uint8_t, 3>>* colours,
                     const std::array<uint8_t, 3>& background, ImageU8* out) {
  if (colours && colours->size() != scene.shapes.size())
    throw std::invalid_argument("render_scene_2d: " + std::to_string(colours->size()) + " colours for " +
                                std::to_string(scene.shapes.size()) + " shapes");
  out->resize(scene.height, scene.width, 3);
  draw_scene(scene, colours, background, out->span());
}

void render_scene_2d(const Scene2D& scene, ImageSpan<uint8_t> out) {
  if (out.empty() || out.height != scene.height || out.width != scene.width || out.channels != 3)
    throw std::invalid_argument("render_scene_2d: a " + std::to_string(out.height) + "x" + std::to_string(out.width) +
                                "x" + std::to_string(out.channels) + " target for a " + std::to_string(scene.height) +
                                "x" + std::to_string(scene.width) + " scene");
  draw_scene(scene, nullptr, kBackground2D, out);
}

namespace {
constexpr int kShift = 4;  // OpenCV fixed-point bits
int fx(float v) { return static_cast<int>(std::lround(v * (1 << kShift))); }
}  // namespace

void render_scene_2d_opencv(const Scene2D& scene, ImageU8* out) {
  out->resize(scene.height, scene.width, 3);
  cv::Mat img(scene.height, scene.width, CV_8UC3, out->data.data());
  img.setTo(cv::Scalar(kBackground2D[0], kBackground2D[1], kBackground2D[2]));
  thread_local std::vector<std::array<float, 2>> outline;
  thread_local std::vector<cv::Point> pts;
  for (const Shape2D& s : scene.shapes) {
    const auto rgb = category_colour_2d(s.category);
    const cv::Scalar c(rgb[0], rgb[1], rgb[2]);
    if (s.category == kCatRectangle) {
      cv::rectangle(img, cv::Point(fx(s.box.x0), fx(s.box.y0)), cv::Point(fx(s.box.x1), fx(s.box.y1)),
                    c, cv::FILLED, cv::LINE_AA, kShift);
    } else if (s.category == kCatCircle) {
      cv::circle(img, cv::Point(fx(s.cx), fx(s.cy)), fx(s.radius), c, cv::FILLED, cv::LINE_AA, kShift);
    } else {
      dummy_polygon(s, &outline);
      pts.resize(outline.size());
      for (size_t i = 0; i < outline.size(); ++i) pts[i] = {fx(outline[i][0]), fx(outline[i][1])};
      const cv::Point* poly = pts.data();
      const int n = static_cast<int>(pts.size());
      cv::fillPoly(img, &poly, &n, 1, c, cv::LINE_AA, kShift);
    }
  }
}

}  // namespace relnav
