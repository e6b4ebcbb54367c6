#include "sim/render/render_gl.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

namespace relnav {
namespace {

// Axis-aligned quad of the given half sizes around `centre`, facing along
// `axis` (0 = x, 1 = y, 2 = z). Winding is arbitrary: the renderer lights both sides.
Mesh quad(int axis, Vec3f centre, float half_u, float half_v,
          std::array<float, 3> colour = {0.8f, 0.8f, 0.8f}) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  MeshPart p;
  p.colour = colour;
  for (int k = 0; k < 4; ++k) {
    Vec3f q = centre;
    q[u] += (k == 1 || k == 2) ? half_u : -half_u;
    q[v] += (k >= 2) ? half_v : -half_v;
    p.positions.push_back(q);
    Vec3f n{0, 0, 0};
    n[axis] = 1;
    p.normals.push_back(n);
  }
  p.indices = {0, 1, 2, 0, 2, 3};
  Mesh m;
  m.name = "quad";
  m.parts.push_back(p);
  return m;
}

// Unit cube centred at the origin, one part per pair of opposite faces.
Mesh unit_box() {
  Mesh m;
  m.name = "box";
  for (int axis = 0; axis < 3; ++axis) {
    MeshPart p;
    p.colour = {0.2f + 0.3f * axis, 0.5f, 0.9f - 0.3f * axis};
    for (float side : {-0.5f, 0.5f}) {
      Vec3f c{0, 0, 0};
      c[axis] = side;
      const Mesh face = quad(axis, c, 0.5f, 0.5f);
      const uint32_t base = static_cast<uint32_t>(p.positions.size());
      for (const Vec3f& q : face.parts[0].positions) p.positions.push_back(q);
      for (Vec3f n : face.parts[0].normals) {
        n[axis] = side > 0 ? 1.f : -1.f;
        p.normals.push_back(n);
      }
      for (uint32_t i : face.parts[0].indices) p.indices.push_back(base + i);
    }
    m.parts.push_back(p);
  }
  return m;
}

Mat4f translate_scale(Vec3f t, Vec3f s = {1, 1, 1}) {
  Mat4f m = kIdentity4;
  m[0] = s[0];
  m[5] = s[1];
  m[10] = s[2];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

// Camera at the origin looking along +x with +z up: image right is world -y.
Camera camera_x(float hfov = 90) {
  Camera c;
  c.hfov_deg = hfov;
  c.near_m = 0.05f;
  c.far_m = 50;
  return c;
}

// The ray through a pixel centre of camera_x, with unit component along +x, so
// the view-axis depth of a hit is its x coordinate.
Vec3f pixel_ray(const Camera& c, int w, int h, int row, int col) {
  const double th = std::tan(c.hfov_deg * M_PI / 360), tv = th * h / w;
  const double xn = (col + 0.5) / w * 2 - 1, yn = 1 - (row + 0.5) / h * 2;
  return {1.f, static_cast<float>(-xn * th), static_cast<float>(yn * tv)};
}

// Column/row of the pixel whose centre is nearest the projection of world point p.
std::array<int, 2> project(const Camera& c, int w, int h, Vec3f p) {
  const double th = std::tan(c.hfov_deg * M_PI / 360), tv = th * h / w;
  const double xn = -p[1] / p[0] / th, yn = p[2] / p[0] / tv;
  return {static_cast<int>(std::floor((xn + 1) / 2 * w)),
          static_cast<int>(std::floor((1 - yn) / 2 * h))};
}

template <typename E>
void expect_throw_with(const std::function<void()>& fn, const std::string& text) {
  try {
    fn();
    ADD_FAILURE() << "no exception, expected one containing '" << text << "'";
  } catch (const E& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(text), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "message spans lines: " << what;
  }
}

TEST(RenderGl, DepthAtCentreOfFacingWallIsItsDistance) {
  GlRenderer r(65, 49);
  const Camera cam = camera_x();
  RenderOutput out;
  for (float d : {1.0f, 2.5f, 4.0f}) {
    const int wall = r.upload_mesh(quad(0, {d, 0, 0}, 20, 20));
    r.render(cam, {{wall, kIdentity4, 1}}, &out);
    ASSERT_EQ(out.depth.height, 49);
    ASSERT_EQ(out.depth.width, 65);
    EXPECT_NEAR(*out.depth.at(24, 32), d, 0.01 * d) << "wall at " << d;
    EXPECT_NEAR(*out.depth.at(24, 32), d, 1e-5 * d) << "exact up to float rounding";
  }
}

TEST(RenderGl, DepthIsViewAxisDistanceOverFrontoParallelWall) {
  GlRenderer r(64, 48);
  const Camera cam = camera_x(100);
  const int wall = r.upload_mesh(quad(0, {2.5f, 0, 0}, 20, 20));
  RenderOutput out;
  r.render(cam, {{wall, kIdentity4, 1}}, &out);
  // Corner pixels are ~1.9x further from the camera centre, yet view-axis depth
  // is the same everywhere on the wall.
  for (int row : {0, 5, 30, 47})
    for (int col : {0, 9, 40, 63}) EXPECT_NEAR(*out.depth.at(row, col), 2.5f, 1e-4f) << row << "," << col;
}

TEST(RenderGl, DepthOnSlantedWallMatchesRayIntersection) {
  GlRenderer r(64, 48);
  const Camera cam = camera_x();
  // Wall through (3, 0, 0) turned 35 degrees about z (model matrix rotation).
  const float a = 35 * static_cast<float>(M_PI) / 180;
  Mat4f rot = kIdentity4;
  rot[0] = std::cos(a);
  rot[1] = std::sin(a);
  rot[4] = -std::sin(a);
  rot[5] = std::cos(a);
  rot[12] = 3;
  const int wall = r.upload_mesh(quad(0, {0, 0, 0}, 30, 30));
  RenderOutput out;
  r.render(cam, {{wall, rot, 1}}, &out);
  const Vec3f n{std::cos(a), std::sin(a), 0};
  for (int row : {2, 24, 45})
    for (int col : {1, 20, 32, 60}) {
      const Vec3f d = pixel_ray(cam, 64, 48, row, col);
      const float t = 3 * n[0] / (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
      EXPECT_NEAR(*out.depth.at(row, col), t, 0.01f * t) << row << "," << col;
    }
}

TEST(RenderGl, GeometryPastFarPlaneIsNothing) {
  GlRenderer r(16, 16);
  Camera cam = camera_x();
  cam.far_m = 3;
  const int wall = r.upload_mesh(quad(0, {4, 0, 0}, 20, 20));
  RenderOutput out;
  r.render(cam, {{wall, kIdentity4, 5}}, &out);
  for (float d : out.depth.data) ASSERT_EQ(d, 0.f);
  for (uint16_t id : out.seg.data) ASSERT_EQ(id, 0);
}

TEST(RenderGl, SegmentationShowsEachInstanceWhereItIsDrawn) {
  const int w = 96, h = 64;
  GlRenderer r(w, h);
  const Camera cam = camera_x();
  const int box = r.upload_mesh(unit_box());
  const std::vector<DrawItem> items = {
      {box, translate_scale({3, 0.9f, 0}, {0.6f, 0.6f, 0.6f}), 7},     // left of centre
      {box, translate_scale({3, -0.9f, 0}, {0.6f, 0.6f, 0.6f}), 9},    // right of centre
      {box, translate_scale({3, 0, 0.9f}, {0.6f, 0.6f, 0.6f}), 1000}}; // above centre
  RenderOutput out;
  r.render(cam, items, &out);
  ASSERT_EQ(out.seg.height, h);
  ASSERT_EQ(out.seg.width, w);
  ASSERT_EQ(out.seg.channels, 1);
  // Front faces at x = 2.7.
  const auto left = project(cam, w, h, {2.7f, 0.9f, 0});
  const auto right = project(cam, w, h, {2.7f, -0.9f, 0});
  const auto top = project(cam, w, h, {2.7f, 0, 0.9f});
  EXPECT_LT(left[0], w / 2);
  EXPECT_GT(right[0], w / 2);
  EXPECT_LT(top[1], h / 2);  // row 0 is the top of the image
  EXPECT_EQ(*out.seg.at(left[1], left[0]), 7);
  EXPECT_EQ(*out.seg.at(right[1], right[0]), 9);
  EXPECT_EQ(*out.seg.at(top[1], top[0]), 1000);
  EXPECT_NEAR(*out.depth.at(left[1], left[0]), 2.7f, 0.027f);
  // Background: centre (between the boxes), corners, below centre.
  const std::pair<int, int> empty[] = {{h / 2, w / 2}, {0, 0}, {h - 1, w - 1}, {h - 3, w / 2}};
  for (auto [row, col] : empty) {
    EXPECT_EQ(*out.seg.at(row, col), 0) << row << "," << col;
    EXPECT_EQ(*out.depth.at(row, col), 0.f) << row << "," << col;
  }
  // Every labelled pixel is one of the drawn ids, and each box covers area.
  int counts[3] = {0, 0, 0};
  for (uint16_t id : out.seg.data) {
    ASSERT_TRUE(id == 0 || id == 7 || id == 9 || id == 1000) << id;
    counts[0] += id == 7;
    counts[1] += id == 9;
    counts[2] += id == 1000;
  }
  for (int c : counts) EXPECT_GT(c, 50);
  EXPECT_NEAR(counts[0], counts[1], 2);  // mirror-symmetric placement
}

TEST(RenderGl, NearerInstanceOccludesFarther) {
  GlRenderer r(32, 32);
  const int wall = r.upload_mesh(quad(0, {0, 0, 0}, 20, 20));
  RenderOutput out;
  // Far wall drawn last must still lose the depth test.
  r.render(camera_x(), {{wall, translate_scale({2, 0, 0}), 2}, {wall, translate_scale({5, 0, 0}), 5}},
           &out);
  EXPECT_EQ(*out.seg.at(16, 16), 2);
  EXPECT_NEAR(*out.depth.at(16, 16), 2.f, 1e-4f);
}

TEST(RenderGl, HeadOnLitFaceHasFullColourAndBackgroundIsClearColour) {
  GlRenderer r(40, 30);
  Lighting light;
  light.direction = {1, 0, 0};  // travels with the camera's view: hits the wall head-on
  light.ambient = 0.2f;
  light.diffuse = 0.8f;
  light.background = {0.1f, 0.2f, 0.3f};
  r.set_lighting(light);
  const std::array<float, 3> colour{0.8f, 0.4f, 0.2f};
  // A small wall in the middle; its model matrix rotates and stretches it, so
  // the normal goes through the normal matrix.
  Mat4f m = kIdentity4;  // x -> y, y -> -x (90 degrees about z), then scale y by 3
  m[0] = 0;
  m[1] = 1;
  m[4] = -3;
  m[5] = 0;
  m[12] = 2;
  const int wall = r.upload_mesh(quad(1, {0, 0, 0}, 0.3f, 0.5f, colour));  // faces y before the rotation
  RenderOutput out;
  r.render(camera_x(), {{wall, m, 3}}, &out);
  ASSERT_EQ(*out.seg.at(15, 20), 3);
  const uint8_t* px = out.rgb.at(15, 20);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], 255 * colour[c], 1.0) << "channel " << c;
  const uint8_t* bg = out.rgb.at(0, 0);
  EXPECT_EQ(*out.seg.at(0, 0), 0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(bg[c], 255 * light.background[c], 1.0) << "channel " << c;

  // Light at 60 degrees to the normal: ambient + diffuse * cos 60.
  light.direction = {1, 0, -std::sqrt(3.f)};
  r.set_lighting(light);
  r.render(camera_x(), {{wall, m, 3}}, &out);
  px = out.rgb.at(15, 20);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], 255 * colour[c] * 0.6, 1.0) << "channel " << c;
}

std::vector<DrawItem> many_boxes(int box) {
  std::vector<DrawItem> items;
  uint16_t id = 1;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j)
      items.push_back({box,
                       translate_scale({2.f + 0.7f * i, -1.5f + 0.75f * j + 0.1f * i, -0.5f + 0.2f * j},
                                       {0.4f, 0.5f + 0.05f * j, 0.3f + 0.1f * i}),
                       id++});
  return items;
}

TEST(RenderGl, SameSceneGivesBitwiseEqualImages) {
  GlRenderer r(80, 60);
  const int box = r.upload_mesh(unit_box());
  const int wall = r.upload_mesh(quad(0, {8, 0, 0}, 10, 10));
  std::vector<DrawItem> items = many_boxes(box);
  items.push_back({wall, kIdentity4, 500});
  Camera cam = camera_x(75);
  cam.forward = {1, 0.1f, -0.05f};
  RenderOutput a, b, other, c;
  r.render(cam, items, &a);
  r.render(camera_x(), {{wall, kIdentity4, 1}}, &other);  // something else in between
  r.render(cam, items, &b);
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_TRUE(a.seg == b.seg);
  GlRenderer fresh(80, 60);
  fresh.upload_mesh(unit_box());
  fresh.upload_mesh(quad(0, {8, 0, 0}, 10, 10));
  fresh.render(cam, items, &c);
  EXPECT_TRUE(a.rgb == c.rgb);
  EXPECT_TRUE(a.depth == c.depth);
  EXPECT_TRUE(a.seg == c.seg);
  EXPECT_FALSE(a.rgb == other.rgb);
}

TEST(RenderGl, TwoRenderersOnOneThreadAlternate) {
  GlRenderer r1(48, 32), r2(20, 24);
  const int w1 = r1.upload_mesh(quad(0, {1.5f, 0, 0}, 20, 20, {0.9f, 0.1f, 0.1f}));
  const int box2 = r2.upload_mesh(unit_box());
  const int w2 = r2.upload_mesh(quad(0, {4, 0, 0}, 20, 20, {0.1f, 0.1f, 0.9f}));
  const std::vector<DrawItem> s1 = {{w1, kIdentity4, 11}};
  const std::vector<DrawItem> s2 = {{box2, translate_scale({2, 0, 0}), 22}, {w2, kIdentity4, 33}};
  RenderOutput ref1, ref2, o;
  r1.render(camera_x(), s1, &ref1);
  r2.render(camera_x(), s2, &ref2);
  EXPECT_NEAR(*ref1.depth.at(16, 24), 1.5f, 1e-4f);
  EXPECT_EQ(*ref2.seg.at(0, 0), 33);
  EXPECT_EQ(*ref2.seg.at(12, 10), 22);
  for (int k = 0; k < 3; ++k) {
    r1.render(camera_x(), s1, &o);
    EXPECT_TRUE(o.rgb == ref1.rgb && o.depth == ref1.depth && o.seg == ref1.seg) << k;
    r2.render(camera_x(), s2, &o);
    EXPECT_TRUE(o.rgb == ref2.rgb && o.depth == ref2.depth && o.seg == ref2.seg) << k;
  }
  // A mesh uploaded to one renderer later still lands in that renderer only.
  const int box1 = r1.upload_mesh(unit_box());
  EXPECT_EQ(box1, 1);
  EXPECT_EQ(r2.mesh_count(), 2);
  r2.render(camera_x(), s2, &o);
  EXPECT_TRUE(o.rgb == ref2.rgb);
}

TEST(RenderGl, RendererPerThreadMatchesSingleThread) {
  const int w = 64, h = 48;
  auto draw = [&](GlRenderer& r, float yaw, RenderOutput* out) {
    const int box = r.upload_mesh(unit_box());
    const int wall = r.upload_mesh(quad(0, {8, 0, 0}, 10, 10));
    std::vector<DrawItem> items = many_boxes(box);
    items.push_back({wall, kIdentity4, 500});
    Camera cam = camera_x(80);
    cam.forward = {std::cos(yaw), std::sin(yaw), 0};
    r.render(cam, items, out);
  };
  RenderOutput ref[2];
  {
    GlRenderer r(w, h);
    draw(r, 0.1f, &ref[0]);
    draw(r, -0.2f, &ref[1]);
  }
  bool same[2] = {false, false};
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      GlRenderer r(w, h);
      RenderOutput out;
      bool ok = true;
      for (int k = 0; k < 20; ++k) {
        draw(r, t == 0 ? 0.1f : -0.2f, &out);
        ok = ok && out.rgb == ref[t].rgb && out.depth == ref[t].depth && out.seg == ref[t].seg;
      }
      same[t] = ok;
    });
  for (auto& th : threads) th.join();
  EXPECT_TRUE(same[0]);
  EXPECT_TRUE(same[1]);
}

// unit_box() rewound counter-clockwise seen from outside (each triangle turned
// to agree with its normals) and marked closed.
Mesh closed_box() {
  Mesh m = unit_box();
  for (MeshPart& p : m.parts)
    for (size_t t = 0; t < p.indices.size(); t += 3) {
      const Vec3f& a = p.positions[p.indices[t]];
      const Vec3f& b = p.positions[p.indices[t + 1]];
      const Vec3f& c = p.positions[p.indices[t + 2]];
      const Vec3f& n = p.normals[p.indices[t]];
      const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const float face[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                             e1[0] * e2[1] - e1[1] * e2[0]};
      if (face[0] * n[0] + face[1] * n[1] + face[2] * n[2] < 0)
        std::swap(p.indices[t + 1], p.indices[t + 2]);
    }
  m.closed = true;
  return m;
}

size_t pixels_with_id(const RenderOutput& out, uint16_t id) {
  return static_cast<size_t>(std::count(out.seg.data.begin(), out.seg.data.end(), id));
}

TEST(RenderGl, ClosedMeshesLookTheSameWithTheirBackFacesCulled) {
  GlRenderer r(64, 48);
  Mesh open = closed_box();
  ASSERT_TRUE(is_closed_solid(open));
  open.closed = false;
  const int culled = r.upload_mesh(closed_box()), plain = r.upload_mesh(open);
  // Turned, stretched, and mirrored (negative determinant: the winding flips).
  const float c = std::cos(0.6f), s = std::sin(0.6f);
  Mat4f turned = translate_scale({3, 0.4f, -0.2f}, {1, 1.5f, 0.7f});
  turned[0] = c;
  turned[1] = s;
  turned[4] = -1.5f * s;
  turned[5] = 1.5f * c;
  const Mat4f mirrored = translate_scale({2.5f, -0.6f, 0.3f}, {-0.8f, 1.2f, 1});
  for (const Mat4f& model : {translate_scale({2, 0, 0}), turned, mirrored}) {
    for (Vec3f forward : {Vec3f{1, 0, 0}, Vec3f{1, 0.3f, -0.2f}, Vec3f{1, -0.2f, 0.25f}}) {
      Camera cam = camera_x(70);
      cam.forward = forward;
      RenderOutput a, b;
      r.render(cam, {{culled, model, 7}}, &a);
      r.render(cam, {{plain, model, 7}}, &b);
      EXPECT_GT(pixels_with_id(a, 7), 50u);
      EXPECT_TRUE(a.rgb == b.rgb && a.depth == b.depth && a.seg == b.seg)
          << "model[0] " << model[0] << " forward " << forward[1] << "," << forward[2];
    }
  }
  // From inside the box only back faces face the camera: the closed box is
  // culled away, the open one is seen all round.
  RenderOutput inside_culled, inside_plain;
  r.render(camera_x(), {{culled, translate_scale({0, 0, 0}, {4, 4, 4}), 7}}, &inside_culled);
  r.render(camera_x(), {{plain, translate_scale({0, 0, 0}, {4, 4, 4}), 7}}, &inside_plain);
  EXPECT_EQ(pixels_with_id(inside_culled, 7), 0u);
  EXPECT_EQ(pixels_with_id(inside_plain, 7), 64u * 48u);
}

// many_boxes, every other one a closed box, and a wall (id 500) behind them;
// uploads 3 meshes to `r`, the closed box's handle in *solid.
std::vector<DrawItem> boxes_before_a_wall(GlRenderer& r, int* solid) {
  const int box = r.upload_mesh(unit_box());
  *solid = r.upload_mesh(closed_box());
  const int wall = r.upload_mesh(quad(0, {8, 0, 0}, 10, 10));
  std::vector<DrawItem> items = many_boxes(box);
  for (size_t i = 0; i < items.size(); i += 2) items[i].mesh = *solid;
  items.push_back({wall, kIdentity4, 500});
  return items;
}

TEST(RenderGl, DrawOrderDoesNotChangeTheImage) {
  GlRenderer r(80, 60);
  int solid = -1;
  const std::vector<DrawItem> items = boxes_before_a_wall(r, &solid);
  Camera cam = camera_x(75);
  cam.forward = {1, 0.1f, -0.05f};
  RenderOutput a, b, c;
  r.render(cam, items, &a);
  std::vector<DrawItem> reversed(items.rbegin(), items.rend());
  r.render(cam, reversed, &b);
  std::vector<DrawItem> interleaved;
  for (size_t i = 0; i < items.size(); i += 2) interleaved.push_back(items[i]);
  for (size_t i = 1; i < items.size(); i += 2) interleaved.push_back(items[i]);
  r.render(cam, interleaved, &c);
  EXPECT_TRUE(a.rgb == b.rgb && a.depth == b.depth && a.seg == b.seg);
  EXPECT_TRUE(a.rgb == c.rgb && a.depth == c.depth && a.seg == c.seg);
  EXPECT_GT(pixels_with_id(a, 500), 0u);
}

// Witness searches count pixels from id-only renders; they must see exactly
// what the agent's full render would.
TEST(RenderGl, IdOnlyRenderIsTheFullRendersSegBitwise) {
  GlRenderer r(80, 60);
  int solid = -1;
  std::vector<DrawItem> items = boxes_before_a_wall(r, &solid);
  items.push_back({solid, translate_scale({2.5f, -0.6f, 0.3f}, {-0.8f, 1.2f, 1}), 400});  // mirrored
  int views = 0;
  for (const std::array<int, 2>& size : {std::array<int, 2>{80, 60}, std::array<int, 2>{33, 47}}) {
    r.resize(size[0], size[1]);
    for (float yaw = -0.6f; yaw <= 0.61f; yaw += 0.2f)
      for (float pitch : {-0.2f, 0.f, 0.15f}) {
        Camera cam = camera_x(75);
        cam.forward = {std::cos(yaw), std::sin(yaw), pitch};
        RenderOutput full;
        ImageU16 ids;
        r.render(cam, items, &full);
        r.render_ids(cam, items, &ids);
        EXPECT_TRUE(ids == full.seg) << "yaw " << yaw << " pitch " << pitch;
        ++views;
      }
  }
  EXPECT_EQ(views, 42);
  // Neither render leaves state that changes the other.
  RenderOutput before, after;
  ImageU16 ids;
  r.render(camera_x(), items, &before);
  r.render_ids(camera_x(), items, &ids);
  r.render(camera_x(), items, &after);
  EXPECT_TRUE(before.rgb == after.rgb && before.depth == after.depth && before.seg == after.seg);
  EXPECT_GT(pixels_with_id(before, 500), 0u);

  expect_throw_with<std::invalid_argument>([&] { r.render_ids(camera_x(), items, nullptr); }, "seg is null");
  Camera bad = camera_x();
  bad.forward = {0, 0, 0};
  expect_throw_with<std::invalid_argument>([&] { r.render_ids(bad, items, &ids); }, "forward is zero");
  expect_throw_with<std::out_of_range>([&] { r.render_ids(camera_x(), {{9, kIdentity4, 1}}, &ids); },
                                       "mesh handle 9 but 3 meshes");
}

// llvmpipe rasterises all contexts of one library copy under one lock, so a
// thread that renders beside another gets its own copy of the driver.
TEST(RenderGl, ConcurrentThreadsRenderThroughTheirOwnDriverCopies) {
  GlRenderer main_thread(32, 32);
  EXPECT_EQ(main_thread.driver_instance(), 0);
  GlRenderer same_thread(16, 16);
  EXPECT_EQ(same_thread.driver_instance(), 0) << "one thread, one driver";
  int other = -1, with_copies_off = -1;
  std::thread([&] {
    GlRenderer r(32, 32);
    other = r.driver_instance();
  }).join();
  EXPECT_GE(other, 1);
  EXPECT_GE(loaded_driver_copies(), 1);
  ASSERT_EQ(setenv("RELNAV_GL_PRIVATE_DRIVERS", "0", 1), 0);
  std::thread([&] {
    GlRenderer r(32, 32);
    with_copies_off = r.driver_instance();
  }).join();
  unsetenv("RELNAV_GL_PRIVATE_DRIVERS");
  EXPECT_EQ(with_copies_off, 0) << "RELNAV_GL_PRIVATE_DRIVERS=0 shares the process's driver";
  // A copy freed by its thread is handed to the next thread, not loaded again.
  const int loaded = loaded_driver_copies();
  std::thread([&] {
    GlRenderer r(32, 32);
    other = r.driver_instance();
  }).join();
  EXPECT_GE(other, 1);
  EXPECT_EQ(loaded_driver_copies(), loaded);
}

TEST(RenderGl, ResizeChangesImageSizeAndKeepsMeshes) {
  GlRenderer r(32, 32);
  const int wall = r.upload_mesh(quad(0, {2, 0, 0}, 20, 20));
  r.resize(50, 20);
  EXPECT_EQ(r.width(), 50);
  EXPECT_EQ(r.height(), 20);
  RenderOutput out;
  r.render(camera_x(), {{wall, kIdentity4, 4}}, &out);
  EXPECT_EQ(out.rgb.width, 50);
  EXPECT_EQ(out.rgb.height, 20);
  EXPECT_EQ(out.rgb.channels, 3);
  EXPECT_EQ(out.depth.width, 50);
  EXPECT_EQ(out.seg.height, 20);
  EXPECT_NEAR(*out.depth.at(19, 49), 2.f, 1e-4f);
  EXPECT_EQ(*out.seg.at(0, 0), 4);
}

TEST(RenderGl, InvalidSizesThrow) {
  expect_throw_with<std::invalid_argument>([] { GlRenderer r(0, 10); }, "image size 0x10 is invalid");
  expect_throw_with<std::invalid_argument>([] { GlRenderer r(10, -3); }, "image size 10x-3");
  expect_throw_with<std::invalid_argument>([] { GlRenderer r(1 << 20, 8); }, "each side must be 1..");
  GlRenderer r(8, 8);
  expect_throw_with<std::invalid_argument>([&] { r.resize(0, 8); }, "image size 0x8 is invalid");
  EXPECT_EQ(r.width(), 8);  // unchanged after the failed resize
}

TEST(RenderGl, BadCameraMeshOrLightThrow) {
  GlRenderer r(8, 8);
  const int wall = r.upload_mesh(quad(0, {2, 0, 0}, 1, 1));
  RenderOutput out;
  const std::vector<DrawItem> items = {{wall, kIdentity4, 1}};
  auto with = [&](const std::function<void(Camera&)>& edit) {
    return [&, edit] {
      Camera c = camera_x();
      edit(c);
      r.render(c, items, &out);
    };
  };
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.hfov_deg = 0; }), "hfov_deg");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.hfov_deg = 180; }), "hfov_deg");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.near_m = 0; }), "near_m < far_m");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.far_m = 0.01f; }), "near_m < far_m");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.forward = {0, 0, 0}; }), "forward is zero");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.up = {2, 0, 0}; }), "parallel");
  expect_throw_with<std::invalid_argument>(with([](Camera& c) { c.position[1] = NAN; }), "finite");
  expect_throw_with<std::out_of_range>([&] { r.render(camera_x(), {{3, kIdentity4, 1}}, &out); },
                                       "mesh handle 3 but 1 meshes");

  Mesh bad = quad(0, {0, 0, 0}, 1, 1);
  bad.parts[0].normals.pop_back();
  expect_throw_with<std::invalid_argument>([&] { r.upload_mesh(bad); }, "3 normals for 4 positions");
  bad = quad(0, {0, 0, 0}, 1, 1);
  bad.parts[0].indices[4] = 4;
  expect_throw_with<std::invalid_argument>([&] { r.upload_mesh(bad); }, "index 4 past its 4 positions");
  bad.parts[0].indices.pop_back();
  expect_throw_with<std::invalid_argument>([&] { r.upload_mesh(bad); }, "not a multiple of 3");
  EXPECT_EQ(r.mesh_count(), 1);

  Lighting l;
  l.direction = {0, 0, 0};
  expect_throw_with<std::invalid_argument>([&] { r.set_lighting(l); }, "light direction");

  // The renderer still works after all that.
  r.render(camera_x(), items, &out);
  EXPECT_EQ(*out.seg.at(4, 4), 1);
}

TEST(RenderGl, MovedRendererKeepsWorking) {
  GlRenderer a(16, 16);
  const int wall = a.upload_mesh(quad(0, {2, 0, 0}, 20, 20));
  GlRenderer b = std::move(a);
  RenderOutput out;
  b.render(camera_x(), {{wall, kIdentity4, 6}}, &out);
  EXPECT_EQ(*out.seg.at(8, 8), 6);
  GlRenderer c(4, 4);
  c = std::move(b);
  c.render(camera_x(), {{wall, kIdentity4, 6}}, &out);
  EXPECT_EQ(out.seg.width, 16);
}

}  // namespace
}  // namespace relnav
