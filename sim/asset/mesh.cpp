#include "sim/asset/mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace relnav {

Box3 bounds_of(const Mesh& mesh) {
  Box3 b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const auto& p : mesh.parts)
    for (const auto& v : p.positions)
      for (int k = 0; k < 3; ++k) {
        b.min[k] = std::min(b.min[k], v[k]);
        b.max[k] = std::max(b.max[k], v[k]);
      }
  return b;
}

bool is_closed_solid(const Mesh& mesh) {
  // Directed edge -> times walked; a closed oriented surface walks each edge
  // once each way (overlapping solids: equally often each way).
  std::map<std::pair<Vec3f, Vec3f>, int> walked;
  double six_volume = 0;
  size_t triangles = 0;
  for (const MeshPart& part : mesh.parts) {
    if (part.indices.size() % 3 != 0) return false;
    for (size_t t = 0; t < part.indices.size(); t += 3) {
      Vec3f v[3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t i = part.indices[t + k];
        if (i >= part.positions.size()) return false;
        v[k] = part.positions[i];
      }
      for (int k = 0; k < 3; ++k) ++walked[{v[k], v[(k + 1) % 3]}];
      const double a[3] = {v[0][0], v[0][1], v[0][2]}, b[3] = {v[1][0], v[1][1], v[1][2]},
                   c[3] = {v[2][0], v[2][1], v[2][2]};
      six_volume += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
                    a[2] * (b[0] * c[1] - b[1] * c[0]);
      ++triangles;
    }
  }
  if (triangles == 0) return false;
  for (const auto& [edge, n] : walked) {
    const auto back = walked.find({edge.second, edge.first});
    if (back == walked.end() || back->second != n) return false;
  }
  return six_volume > 0;
}

}  // namespace relnav
