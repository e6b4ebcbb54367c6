// Anti-aliased 2D fills for the choice task. OpenCV's LINE_AA polygons were
// too slow for the task's step rate (docs/task-2d.md, "Drawing"),
// so shapes are filled by coverage spans instead: each row is solid between the fully covered bounds and only the ~1 px edge
// band is shaded. Coverage is clamp(signed distance + 0.5, 0, 1), the usual
// distance-based approximation of pixel area. Pixel (x, y) is centred at
// integer coordinates, as in OpenCV.
#pragma once

#include <array>
#include <cstdint>

#include "sim/env/image.h"

namespace relnav {

// A convex region as the intersection of half-planes a*x + b*y + c >= 0 with
// (a, b) of unit length, so that a*x + b*y + c is the distance inside an edge.
struct ConvexPart {
  static constexpr int kMaxEdges = 8;
  int num_edges = 0;
  float a[kMaxEdges], b[kMaxEdges], c[kMaxEdges];
  float inv_a[kMaxEdges];  // 1/a, 0 where the edge is horizontal
  float x0, y0, x1, y1;  // bounding box of the vertices
};

// Builds the part from a convex polygon (either winding, at most kMaxEdges).
ConvexPart convex_part(const std::array<float, 2>* pts, int n);

// Fills the union of `parts` (which should overlap where they meet, so that no
// seam shows) with `rgb`. The image must have 3 channels.
void fill_parts(ImageSpan<uint8_t> img, const ConvexPart* parts, int num_parts, const std::array<uint8_t, 3>& rgb);

void fill_circle(ImageSpan<uint8_t> img, float cx, float cy, float radius, const std::array<uint8_t, 3>& rgb);

void fill_background(ImageSpan<uint8_t> img, const std::array<uint8_t, 3>& rgb);

inline void fill_parts(ImageU8* img, const ConvexPart* parts, int num_parts, const std::array<uint8_t, 3>& rgb) {
  fill_parts(img->span(), parts, num_parts, rgb);
}
inline void fill_circle(ImageU8* img, float cx, float cy, float radius, const std::array<uint8_t, 3>& rgb) {
  fill_circle(img->span(), cx, cy, radius, rgb);
}
inline void fill_background(ImageU8* img, const std::array<uint8_t, 3>& rgb) { fill_background(img->span(), rgb); }

}  // namespace relnav
