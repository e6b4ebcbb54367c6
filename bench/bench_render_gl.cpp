// Frames per second of the OSMesa renderer (sim/render/render_gl.h): one draw of a
// ~5,000-triangle room plus readback of RGB, depth and segmentation.
//   build/bench/bench_render_gl
// threads:2 runs two threads, each with its own renderer; frames/s is their total.
#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/render/render_gl.h"

namespace relnav {
namespace {

Mesh box_mesh(std::array<float, 3> colour) {
  MeshPart p;
  p.colour = colour;
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {-0.5f, 0.5f}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const uint32_t base = static_cast<uint32_t>(p.positions.size());
      for (int k = 0; k < 4; ++k) {
        Vec3f q{0, 0, 0}, n{0, 0, 0};
        q[axis] = side;
        q[u] = (k == 1 || k == 2) ? 0.5f : -0.5f;
        q[v] = k >= 2 ? 0.5f : -0.5f;
        n[axis] = side > 0 ? 1.f : -1.f;
        p.positions.push_back(q);
        p.normals.push_back(n);
      }
      for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) p.indices.push_back(base + i);
    }
  Mesh m;
  m.name = "box";
  m.parts.push_back(p);
  return m;
}

// A vase: a radius profile revolved about z, 16 segments, with a bottom cap.
// 144 triangles; body and cap are separate parts (two colours).
Mesh vase_mesh() {
  constexpr int kSeg = 16;
  const float profile[][2] = {{0.10f, 0.f}, {0.16f, 0.08f}, {0.14f, 0.2f}, {0.07f, 0.3f}, {0.09f, 0.38f}};
  constexpr int kRings = 5;
  MeshPart body, cap;
  body.colour = {0.7f, 0.3f, 0.25f};
  cap.colour = {0.3f, 0.3f, 0.35f};
  for (int r = 0; r < kRings; ++r)
    for (int s = 0; s < kSeg; ++s) {
      const float a = 2 * static_cast<float>(M_PI) * s / kSeg;
      const float rad = profile[r][0], z = profile[r][1];
      body.positions.push_back({rad * std::cos(a), rad * std::sin(a), z});
      body.normals.push_back({std::cos(a), std::sin(a), 0});  // radial: good enough to shade
    }
  for (int r = 0; r + 1 < kRings; ++r)
    for (int s = 0; s < kSeg; ++s) {
      const uint32_t i0 = r * kSeg + s, i1 = r * kSeg + (s + 1) % kSeg;
      const uint32_t j0 = i0 + kSeg, j1 = i1 + kSeg;
      body.indices.insert(body.indices.end(), {i0, i1, j1, i0, j1, j0});
    }
  cap.positions.push_back({0, 0, 0});
  cap.normals.push_back({0, 0, -1});
  for (int s = 0; s < kSeg; ++s) {
    cap.positions.push_back(body.positions[s]);
    cap.normals.push_back({0, 0, -1});
    cap.indices.insert(cap.indices.end(), {0u, 1u + s, 1u + (s + 1) % kSeg});
  }
  Mesh m;
  m.name = "vase";
  m.parts = {body, cap};
  return m;
}

Mat4f place(Vec3f t, Vec3f s) {
  Mat4f m = kIdentity4;
  m[0] = s[0];
  m[5] = s[1];
  m[10] = s[2];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

// An 8 x 8 m room: floor, four walls, 48 boxes and 30 vases on a grid.
struct Scene {
  std::vector<DrawItem> items;
  size_t triangles = 0;
};

Scene build_scene(GlRenderer* r) {
  const Mesh wall = box_mesh({0.8f, 0.8f, 0.75f}), box = box_mesh({0.3f, 0.5f, 0.8f}), vase = vase_mesh();
  const int wall_h = r->upload_mesh(wall), box_h = r->upload_mesh(box), vase_h = r->upload_mesh(vase);
  Scene s;
  uint16_t id = 1;
  auto add = [&](int mesh, size_t tris, const Mat4f& m) {
    s.items.push_back({mesh, m, id++});
    s.triangles += tris;
  };
  add(wall_h, wall.triangle_count(), place({0, 0, -0.05f}, {8, 8, 0.1f}));
  for (int k = 0; k < 4; ++k) {
    const float sx = k < 2 ? 0.1f : 8, sy = k < 2 ? 8 : 0.1f;
    const float x = k == 0 ? -4 : k == 1 ? 4 : 0, y = k == 2 ? -4 : k == 3 ? 4 : 0;
    add(wall_h, wall.triangle_count(), place({x, y, 1.25f}, {sx, sy, 2.5f}));
  }
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 6; ++j)
      add(box_h, box.triangle_count(),
          place({-3.2f + 0.9f * i, -3.f + 1.2f * j, 0.2f}, {0.4f, 0.5f, 0.4f + 0.05f * (i % 3)}));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j)
      add(vase_h, vase.triangle_count(),
          place({-2.7f + 0.9f * i, -2.4f + 1.2f * j, 0.4f}, {1.5f, 1.5f, 1.5f}));
  return s;
}

void BM_RenderGl(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  GlRenderer r(size, size);  // one per benchmark thread
  const Scene scene = build_scene(&r);
  RenderOutput out;
  Camera cam;
  cam.position = {0, 0, 1.2f};
  cam.hfov_deg = 90;
  int frame = 0;
  for (auto _ : state) {
    // Walk the camera around the room so every frame draws a different view.
    const float yaw = 2 * static_cast<float>(M_PI) * (frame++ % 32) / 32;
    cam.forward = {std::cos(yaw), std::sin(yaw), -0.35f};
    r.render(cam, scene.items, &out);
    benchmark::DoNotOptimize(out.seg.data.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = benchmark::Counter(static_cast<double>(scene.triangles),
                                                   benchmark::Counter::kAvgThreads);
}
BENCHMARK(BM_RenderGl)->ArgName("size")->Arg(128)->Arg(256)->UseRealTime();
BENCHMARK(BM_RenderGl)->ArgName("size")->Arg(128)->Threads(2)->UseRealTime();

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
