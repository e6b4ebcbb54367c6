// Triangle meshes as the 3D world hands them to the renderer and to Bullet.
// Units are metres; axes are right-handed with +z up (see docs/task-3d.md, "Conventions").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graph/geometry.h"

namespace relnav {

// One material's triangles. Vertices are not shared between parts, so each
// part can be drawn in one call with one flat colour.
struct MeshPart {
  std::string material;
  std::array<float, 3> colour{0.8f, 0.8f, 0.8f};  // linear RGB in [0, 1]
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;        // one per position
  std::vector<uint32_t> indices;     // three per triangle, into positions
};

struct Mesh {
  std::string name;  // asset name, e.g. "shelf"
  std::vector<MeshPart> parts;
  // The triangles bound solids and wind counter-clockwise seen from outside, so
  // the renderer may skip faces turned away from the camera (set it only where
  // is_closed_solid says so; a wrong flag makes surfaces vanish).
  bool closed = false;
  size_t triangle_count() const {
    size_t n = 0;
    for (const auto& p : parts) n += p.indices.size() / 3;
    return n;
  }
};

// Box of every part's positions (min > max on each axis when there are none).
Box3 bounds_of(const Mesh& mesh);

// True when every edge of every triangle (by exact vertex position, across
// parts) is matched by the same edge walked the other way, and the enclosed
// volume is positive: a union of closed, outward-wound surfaces.
bool is_closed_solid(const Mesh& mesh);

}  // namespace relnav
