// The geometry types every layer shares: metres (3D) or pixels (2D), +z up in
// 3D. Plain data; the operations live with the code that needs them.
#pragma once

#include <array>

namespace relnav {

using Vec3f = std::array<float, 3>;
using Quat = std::array<float, 4>;    // x, y, z, w
using Mat4f = std::array<float, 16>;  // column-major, as OpenGL takes it

constexpr Mat4f kIdentity4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// Axis-aligned box, min <= max on every axis (an empty one has min > max). A
// support surface is a flat box (min z == max z) at the surface's height.
struct Box3 {
  Vec3f min{};
  Vec3f max{};
  Vec3f centre() const {
    return {0.5f * (min[0] + max[0]), 0.5f * (min[1] + max[1]), 0.5f * (min[2] + max[2])};
  }
  Vec3f size() const { return {max[0] - min[0], max[1] - min[1], max[2] - min[2]}; }
};

struct Pose3 {
  Vec3f position{0, 0, 0};       // of the asset's origin (bottom centre of its footprint)
  Quat orientation{0, 0, 0, 1};  // asset -> world rotation
};

// Axis-aligned rectangle on the floor (x-y, metres).
struct Rect2 {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Axis-aligned box in image pixels, y pointing down.
struct Box2 {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float cx() const { return 0.5f * (x0 + x1); }
  float cy() const { return 0.5f * (y0 + y1); }
};

}  // namespace relnav
