#include "sim/task2d/raster_2d.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/task2d/render_2d.h"

namespace relnav {
namespace {

constexpr std::array<uint8_t, 3> kWhite{255, 255, 255}, kBlack{0, 0, 0};

ImageU8 blank(int w = 64, int h = 64) {
  ImageU8 img;
  img.resize(h, w, 3);
  fill_background(&img, kWhite);
  return img;
}

// Covered area in pixels, from how dark each pixel became.
double ink(const ImageU8& img) {
  double s = 0;
  for (size_t i = 0; i < img.data.size(); i += 3) s += (255.0 - img.data[i]) / 255.0;
  return s;
}

TEST(Raster2D, AxisAlignedSquareHasCrispInteriorAndHalfCoveredEdges) {
  ImageU8 img = blank();
  const std::array<float, 2> sq[4] = {{10, 10}, {30, 10}, {30, 30}, {10, 30}};
  const ConvexPart p = convex_part(sq, 4);
  fill_parts(&img, &p, 1, kBlack);
  EXPECT_EQ(img.at(20, 20)[0], 0);
  EXPECT_EQ(img.at(20, 11)[0], 0);
  EXPECT_EQ(img.at(20, 10)[0], 128);  // pixel centre on the edge: half covered
  EXPECT_EQ(img.at(20, 9)[0], 255);
  EXPECT_NEAR(ink(img), 400.0, 1.0);
}

TEST(Raster2D, WindingDoesNotMatter) {
  ImageU8 a = blank(), b = blank();
  const std::array<float, 2> cw[3] = {{5, 5}, {40, 12}, {15, 50}};
  const std::array<float, 2> ccw[3] = {{5, 5}, {15, 50}, {40, 12}};
  const ConvexPart pa = convex_part(cw, 3), pb = convex_part(ccw, 3);
  fill_parts(&a, &pa, 1, kBlack);
  fill_parts(&b, &pb, 1, kBlack);
  // Same coverage up to float rounding of the edge equations.
  for (size_t i = 0; i < a.data.size(); ++i) ASSERT_LE(std::abs(a.data[i] - b.data[i]), 1);
  const double area = 0.5 * std::fabs((40 - 5) * (50 - 5) - (15 - 5) * (12 - 5));
  EXPECT_NEAR(ink(a), area, 0.02 * area);
}

TEST(Raster2D, CircleAreaMatches) {
  for (float r : {3.3f, 7.5f, 20.f}) {
    ImageU8 img = blank();
    fill_circle(&img, 31.3f, 30.7f, r, kBlack);
    const double area = M_PI * r * r;
    EXPECT_NEAR(ink(img), area, 0.02 * area) << "r " << r;
    EXPECT_EQ(img.at(31, 31)[0], 0);
  }
}

TEST(Raster2D, ShapesClippedAtTheBorderStayInBounds) {
  ImageU8 img = blank(32, 32);
  fill_circle(&img, -2, 16, 10, kBlack);
  const std::array<float, 2> tri[3] = {{20, -10}, {50, 20}, {25, 40}};
  const ConvexPart p = convex_part(tri, 3);
  fill_parts(&img, &p, 1, kBlack);
  EXPECT_EQ(img.at(16, 0)[0], 0);
  EXPECT_EQ(img.at(16, 31)[0], 0);
}

TEST(Raster2D, UnionOfPartsHasNoSeams) {
  // A large star and cross: every pixel well inside the outline is solid.
  for (int cat : {kCatStar, kCatCross}) {
    ImageU8 img = blank();
    Shape2D s;
    s.category = cat;
    s.cx = 32.2f;
    s.cy = 31.7f;
    s.radius = 28;
    s.rotation = 0.37f;
    ConvexPart parts[6];
    fill_parts(&img, parts, shape_parts(s, parts), kBlack);
    // Inside the inner radius (star) / the centre square (cross) minus 1 px.
    const float inner = (cat == kCatStar ? kStarInnerRadius * std::cos(static_cast<float>(M_PI) / 5)
                                         : kCrossHalfWidth) * s.radius - 1.f;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        if (std::hypot(x - s.cx, y - s.cy) < inner) {
          ASSERT_EQ(img.at(y, x)[0], 0) << "category " << cat << " at " << x << "," << y;
        }
  }
}

TEST(Render2D, MatchesOpenCvReferenceClosely) {
  Env2DConfig cfg;
  cfg.max_distractors = 75;
  cfg.dummy_types = parse_dummy_types("6");
  double total_diff = 0;
  size_t big = 0, n = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    Scene2D scene;
    generate_scene_2d(cfg, &rng, &scene);
    ImageU8 ours, ref;
    render_scene_2d(scene, &ours);
    render_scene_2d_opencv(scene, &ref);
    for (size_t i = 0; i < ours.data.size(); ++i) {
      const int d = std::abs(int(ours.data[i]) - int(ref.data[i]));
      total_diff += d;
      big += d > 96;
      ++n;
    }
  }
  // Both draw the same geometry. OpenCV's LINE_AA grows every shape by ~0.65 px
  // (measured here: +0.68 px of ink per unit perimeter on a triangle, +0.61 on
  // a circle) where ours is area-exact (tests above), so they part along every
  // edge band: measured mean 7.5 levels, 2.2% of samples off by more than 96.
  // A missing or misplaced shape would blow through both bounds.
  EXPECT_LT(total_diff / static_cast<double>(n), 10.0);
  EXPECT_LT(static_cast<double>(big) / static_cast<double>(n), 0.03);
}

}  // namespace
}  // namespace relnav
