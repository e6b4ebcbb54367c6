#include "sim/asset/mesh.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace relnav {
namespace {

// Axis-aligned box, faces counter-clockwise seen from outside, four
// vertices per face (as the asset generator writes them).
MeshPart box_part(Vec3f lo, Vec3f hi) {
  static constexpr int kFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  MeshPart p;
  for (const auto& f : kFaces) {
    const uint32_t base = static_cast<uint32_t>(p.positions.size());
    for (int k = 0; k < 4; ++k) {
      const int c = f[k];
      p.positions.push_back({c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]});
      p.normals.push_back({0, 0, 1});  // not looked at
    }
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) p.indices.push_back(base + i);
  }
  return p;
}

Mesh mesh_of(std::vector<MeshPart> parts) {
  Mesh m;
  m.name = "test";
  m.parts = std::move(parts);
  return m;
}

TEST(Mesh, OutwardWoundBoxIsClosed) {
  EXPECT_TRUE(is_closed_solid(mesh_of({box_part({0, 0, 0}, {1, 2, 3})})));
}

TEST(Mesh, InsideOutBoxIsNotClosed) {
  MeshPart p = box_part({0, 0, 0}, {1, 1, 1});
  for (size_t t = 0; t < p.indices.size(); t += 3) std::swap(p.indices[t + 1], p.indices[t + 2]);
  EXPECT_FALSE(is_closed_solid(mesh_of({p})));
}

TEST(Mesh, BoxWithAFaceMissingIsNotClosed) {
  MeshPart p = box_part({0, 0, 0}, {1, 1, 1});
  p.indices.resize(p.indices.size() - 6);
  EXPECT_FALSE(is_closed_solid(mesh_of({p})));
}

TEST(Mesh, OneFlippedTriangleMakesItOpen) {
  MeshPart p = box_part({0, 0, 0}, {1, 1, 1});
  std::swap(p.indices[7], p.indices[8]);
  EXPECT_FALSE(is_closed_solid(mesh_of({p})));
}

TEST(Mesh, SolidsTouchingOrSplitAcrossPartsAreClosed) {
  // A shelf-like union: two boxes sharing a face edge, in two parts (two materials).
  EXPECT_TRUE(is_closed_solid(mesh_of({box_part({0, 0, 0}, {1, 1, 1}), box_part({1, 0, 0}, {2, 1, 1})})));
  // One box's faces spread over two parts.
  MeshPart a = box_part({0, 0, 0}, {1, 1, 1}), b = a;
  a.indices.resize(18);
  b.indices.erase(b.indices.begin(), b.indices.begin() + 18);
  EXPECT_TRUE(is_closed_solid(mesh_of({a, b})));
  EXPECT_FALSE(is_closed_solid(mesh_of({a})));
}

TEST(Mesh, EmptyOrBrokenMeshesAreNotClosed) {
  EXPECT_FALSE(is_closed_solid(mesh_of({})));
  MeshPart p = box_part({0, 0, 0}, {1, 1, 1});
  p.indices.back() = 999;
  EXPECT_FALSE(is_closed_solid(mesh_of({p})));
  p = box_part({0, 0, 0}, {1, 1, 1});
  p.indices.pop_back();
  EXPECT_FALSE(is_closed_solid(mesh_of({p})));
}

}  // namespace
}  // namespace relnav
