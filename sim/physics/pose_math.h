// Exact pose and box arithmetic shared by the world spec builders and World3D.
// Header-only so that both inline the same code.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "graph/geometry.h"

namespace relnav::pose_math {

constexpr double kPi = 3.14159265358979323846;

using Mat3f = std::array<float, 9>;  // row-major

inline Mat3f rotation_of(const Quat& q) {
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

// Exact rotation by k quarter turns about +z (entries 0 and +-1 only).
inline Mat3f quarter_rotation(int k) {
  const int m = ((k % 4) + 4) % 4;
  const float c = m == 0 ? 1.f : m == 2 ? -1.f : 0.f;
  const float s = m == 1 ? 1.f : m == 3 ? -1.f : 0.f;
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

inline Vec3f apply(const Mat3f& r, const Vec3f& v) {
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}

inline Mat4f model_matrix(const Mat3f& r, const Vec3f& t, const Vec3f& s) {
  Mat4f m = kIdentity4;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) m[col * 4 + row] = r[row * 3 + col] * s[col];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

// Quarter turns of a static body's orientation; nullopt unless it is a turn
// about +z by a multiple of 90 degrees.
inline std::optional<int> quarter_turns_of(const Quat& q) {
  const double n = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] +
                             double(q[3]) * q[3]);
  if (!(n > 0.5)) return std::nullopt;
  if (std::fabs(q[0] / n) > 1e-4 || std::fabs(q[1] / n) > 1e-4) return std::nullopt;
  const double angle = 2 * std::atan2(q[2] / n, q[3] / n);
  const double k = std::round(angle / (kPi / 2));
  if (std::fabs(angle - k * kPi / 2) > 1e-3) return std::nullopt;
  return static_cast<int>(k);
}

inline Box3 scaled_box(const Box3& b, const Vec3f& s) {
  return {{b.min[0] * s[0], b.min[1] * s[1], b.min[2] * s[2]},
          {b.max[0] * s[0], b.max[1] * s[1], b.max[2] * s[2]}};
}

inline Box3 quarter_box(const Box3& b, const Vec3f& p, int k) {
  const int m = ((k % 4) + 4) % 4;
  Box3 o;
  switch (m) {
    case 0: o = b; break;
    case 1: o = {{-b.max[1], b.min[0], b.min[2]}, {-b.min[1], b.max[0], b.max[2]}}; break;
    case 2: o = {{-b.max[0], -b.max[1], b.min[2]}, {-b.min[0], -b.min[1], b.max[2]}}; break;
    default: o = {{b.min[1], -b.max[0], b.min[2]}, {b.max[1], -b.min[0], b.max[2]}}; break;
  }
  for (int i = 0; i < 3; ++i) {
    o.min[i] += p[i];
    o.max[i] += p[i];
  }
  return o;
}

inline Box3 empty_box() {
  const float inf = std::numeric_limits<float>::infinity();
  return {{inf, inf, inf}, {-inf, -inf, -inf}};
}

inline void grow(Box3* b, const Vec3f& v) {
  for (int i = 0; i < 3; ++i) {
    b->min[i] = std::min(b->min[i], v[i]);
    b->max[i] = std::max(b->max[i], v[i]);
  }
}

}  // namespace relnav::pose_math
