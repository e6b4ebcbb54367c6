#include "sim/task2d/raster_2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace relnav {

namespace {

inline uint8_t blend(uint8_t dst, uint8_t src, float cov) {
  return static_cast<uint8_t>(static_cast<float>(dst) + (static_cast<float>(src) - dst) * cov + 0.5f);
}

inline void put(uint8_t* p, const std::array<uint8_t, 3>& rgb, float cov) {
  if (cov >= 1.f) {
    p[0] = rgb[0];
    p[1] = rgb[1];
    p[2] = rgb[2];
  } else if (cov > 0.f) {
    p[0] = blend(p[0], rgb[0], cov);
    p[1] = blend(p[1], rgb[1], cov);
    p[2] = blend(p[2], rgb[2], cov);
  }
}

constexpr float kFlat = 1e-6f;

// floor/ceil for the small coordinates used here (|v| < 2^20), without the
// libm calls that baseline x86-64 makes of std::floor.
inline int fast_floor(float v) {
  const int i = static_cast<int>(v);
  return i - (static_cast<float>(i) > v);
}
inline int fast_ceil(float v) {
  const int i = static_cast<int>(v);
  return i + (static_cast<float>(i) < v);
}

// Pixels [lo, hi] of the row that the part touches (every edge distance
// > -0.5); k[i] = b[i] * y + c[i]. Returns false when the row misses the part.
inline bool row_span(const ConvexPart& p, const float* k, float xmin, float xmax, int* lo, int* hi) {
  float l = xmin, r = xmax;
  for (int i = 0; i < p.num_edges; ++i) {
    const float a = p.a[i];
    if (a > kFlat) {
      l = std::max(l, (-0.5f - k[i]) * p.inv_a[i]);
    } else if (a < -kFlat) {
      r = std::min(r, (-0.5f - k[i]) * p.inv_a[i]);
    } else if (k[i] <= -0.5f) {
      return false;
    }
  }
  // Near-vertical edges can push bounds far out; keep them where ints are exact.
  *lo = fast_ceil(std::min(l, xmax + 1.f));
  *hi = fast_floor(std::max(r, xmin - 1.f));
  return *lo <= *hi;
}

// The fully covered pixels [flo, fhi] of a touched row (every edge distance
// >= 0.5); flo > fhi when there are none.
inline void full_span(const ConvexPart& p, const float* k, int lo, int hi, int* flo, int* fhi) {
  float l = static_cast<float>(lo), r = static_cast<float>(hi);
  for (int i = 0; i < p.num_edges; ++i) {
    const float a = p.a[i];
    if (a > kFlat) {
      l = std::max(l, (0.5f - k[i]) * p.inv_a[i]);
    } else if (a < -kFlat) {
      r = std::min(r, (0.5f - k[i]) * p.inv_a[i]);
    } else if (k[i] < 0.5f) {
      *flo = hi + 1;
      *fhi = hi;
      return;
    }
  }
  *flo = fast_ceil(std::min(l, static_cast<float>(hi) + 1.f));
  *fhi = fast_floor(std::max(r, static_cast<float>(lo) - 1.f));
  if (*flo > *fhi) {
    *flo = hi + 1;
    *fhi = hi;
  }
}

// cov[x - lo] = coverage of pixels lo..hi of the row, or the max of it and
// what cov holds when `accumulate`. Written as flat loops over x so that the
// compiler vectorises them.
inline void row_coverage(const ConvexPart& p, const float* k, int lo, int hi, float* tmp, float* cov,
                         bool accumulate) {
  const int n = hi - lo + 1;
  const float x0 = static_cast<float>(lo);
  for (int j = 0; j < n; ++j) tmp[j] = p.a[0] * (x0 + static_cast<float>(j)) + k[0];
  for (int i = 1; i < p.num_edges; ++i) {
    const float a = p.a[i], ki = k[i];
    for (int j = 0; j < n; ++j) tmp[j] = std::min(tmp[j], a * (x0 + static_cast<float>(j)) + ki);
  }
  if (accumulate) {
    for (int j = 0; j < n; ++j) cov[j] = std::max(cov[j], std::min(std::max(tmp[j] + 0.5f, 0.f), 1.f));
  } else {
    for (int j = 0; j < n; ++j) cov[j] = std::min(std::max(tmp[j] + 0.5f, 0.f), 1.f);
  }
}

// Blends `rgb` over pixels lo..hi of `row` by coverage; full coverage writes
// the exact colour.
inline void blend_row(uint8_t* row, int lo, int hi, const float* cov, const std::array<uint8_t, 3>& rgb) {
  for (int x = lo; x <= hi; ++x) put(row + 3 * x, rgb, cov[x - lo]);
}

}  // namespace

ConvexPart convex_part(const std::array<float, 2>* pts, int n) {
  if (n < 3 || n > ConvexPart::kMaxEdges) throw std::invalid_argument("convex_part: 3..8 vertices");
  ConvexPart p;
  p.num_edges = n;
  float area2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto& u = pts[i];
    const auto& v = pts[(i + 1) % n];
    area2 += u[0] * v[1] - v[0] * u[1];
  }
  // Interior lies left of each edge for positive area (y down: clockwise on screen).
  const float sign = area2 >= 0 ? 1.f : -1.f;
  p.x0 = p.x1 = pts[0][0];
  p.y0 = p.y1 = pts[0][1];
  for (int i = 0; i < n; ++i) {
    const auto& u = pts[i];
    const auto& v = pts[(i + 1) % n];
    const float dx = v[0] - u[0], dy = v[1] - u[1];
    const float len = std::sqrt(dx * dx + dy * dy);
    const float a = len > 0 ? -dy / len * sign : 0.f, b = len > 0 ? dx / len * sign : 0.f;
    p.a[i] = a;
    p.b[i] = b;
    p.c[i] = -(a * u[0] + b * u[1]);
    p.inv_a[i] = std::fabs(a) > kFlat ? 1.f / a : 0.f;
    p.x0 = std::min(p.x0, u[0]);
    p.x1 = std::max(p.x1, u[0]);
    p.y0 = std::min(p.y0, u[1]);
    p.y1 = std::max(p.y1, u[1]);
  }
  return p;
}

void fill_parts(ImageSpan<uint8_t> img, const ConvexPart* parts, int num_parts, const std::array<uint8_t, 3>& rgb) {
  if (num_parts <= 0) return;
  float bx0 = parts[0].x0, by0 = parts[0].y0, bx1 = parts[0].x1, by1 = parts[0].y1;
  for (int q = 1; q < num_parts; ++q) {
    bx0 = std::min(bx0, parts[q].x0);
    by0 = std::min(by0, parts[q].y0);
    bx1 = std::max(bx1, parts[q].x1);
    by1 = std::max(by1, parts[q].y1);
  }
  const int W = img.width, H = img.height;
  const int ylo = std::max(0, fast_ceil(by0 - 0.5f));
  const int yhi = std::min(H - 1, fast_floor(by1 + 0.5f));
  const float xmin = std::max(0.f, bx0 - 0.5f), xmax = std::min(static_cast<float>(W - 1), bx1 + 0.5f);
  if (ylo > yhi || xmin > xmax) return;
  thread_local std::vector<float> cov_buf, tmp_buf;
  cov_buf.resize(static_cast<size_t>(W));
  tmp_buf.resize(static_cast<size_t>(W));
  float* cov = cov_buf.data();
  float* tmp = tmp_buf.data();
  float k[ConvexPart::kMaxEdges];
  for (int y = ylo; y <= yhi; ++y) {
    uint8_t* row = img.at(y, 0);
    if (num_parts == 1) {
      const ConvexPart& p = parts[0];
      for (int i = 0; i < p.num_edges; ++i) k[i] = p.b[i] * static_cast<float>(y) + p.c[i];
      int lo, hi, flo, fhi;
      if (!row_span(p, k, xmin, xmax, &lo, &hi)) continue;
      // Solid between the full bounds; only the edge bands are shaded.
      full_span(p, k, lo, hi, &flo, &fhi);
      auto shade = [&](int x) {
        float d = p.a[0] * static_cast<float>(x) + k[0];
        for (int i = 1; i < p.num_edges; ++i) d = std::min(d, p.a[i] * static_cast<float>(x) + k[i]);
        put(row + 3 * x, rgb, std::min(std::max(d + 0.5f, 0.f), 1.f));
      };
      for (int x = lo; x < flo; ++x) shade(x);
      for (int x = flo; x <= fhi; ++x) {
        uint8_t* q = row + 3 * x;
        q[0] = rgb[0];
        q[1] = rgb[1];
        q[2] = rgb[2];
      }
      for (int x = fhi + 1; x <= hi; ++x) shade(x);
      continue;
    }
    // Union: coverage is the max over the (overlapping) parts.
    const int rlo = fast_ceil(xmin), rhi = fast_floor(xmax);
    std::fill(cov, cov + (rhi - rlo + 1), 0.f);
    int used_lo = rhi + 1, used_hi = rlo - 1;
    for (int q = 0; q < num_parts; ++q) {
      const ConvexPart& p = parts[q];
      for (int i = 0; i < p.num_edges; ++i) k[i] = p.b[i] * static_cast<float>(y) + p.c[i];
      int lo, hi;
      if (!row_span(p, k, xmin, xmax, &lo, &hi)) continue;
      row_coverage(p, k, lo, hi, tmp, cov + (lo - rlo), true);
      used_lo = std::min(used_lo, lo);
      used_hi = std::max(used_hi, hi);
    }
    if (used_lo <= used_hi) blend_row(row, used_lo, used_hi, cov + (used_lo - rlo), rgb);
  }
}

void fill_circle(ImageSpan<uint8_t> img, float cx, float cy, float radius, const std::array<uint8_t, 3>& rgb) {
  const int W = img.width, H = img.height;
  const float ro = radius + 0.5f, ri = radius - 0.5f;
  const int ylo = std::max(0, fast_ceil((cy - ro)));
  const int yhi = std::min(H - 1, fast_floor((cy + ro)));
  for (int y = ylo; y <= yhi; ++y) {
    const float dy = static_cast<float>(y) - cy;
    const float wo2 = ro * ro - dy * dy;
    if (wo2 < 0) continue;
    const float wo = std::sqrt(wo2);
    const float wi2 = ri > 0 ? ri * ri - dy * dy : -1.f;
    const float wi = wi2 > 0 ? std::sqrt(wi2) : -1.f;
    const int lo = std::max(0, fast_ceil((cx - wo)));
    const int hi = std::min(W - 1, fast_floor((cx + wo)));
    uint8_t* row = img.at(y, 0);
    for (int x = lo; x <= hi; ++x) {
      const float dx = static_cast<float>(x) - cx;
      float cov;
      if (wi >= 0 && std::fabs(dx) <= wi)
        cov = 1.f;
      else
        cov = std::clamp(ro - std::sqrt(dx * dx + dy * dy), 0.f, 1.f);
      put(row + 3 * x, rgb, cov);
    }
  }
}

void fill_background(ImageSpan<uint8_t> img, const std::array<uint8_t, 3>& rgb) {
  if (img.empty()) return;
  uint8_t* p = img.data;
  const size_t row = static_cast<size_t>(img.width) * 3;
  for (size_t x = 0; x < row; x += 3) {
    p[x] = rgb[0];
    p[x + 1] = rgb[1];
    p[x + 2] = rgb[2];
  }
  for (int y = 1; y < img.height; ++y) std::memcpy(p + y * row, p, row);
}

}  // namespace relnav
