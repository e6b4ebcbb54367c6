// The 2D relational choice scene: two planes (rectangles), two circles, and
// optional distractors, generated from a seed. Geometry is in image pixels.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graph/relations_2d.h"
#include "graph/scene_graph.h"
#include "sim/base/rng.h"

namespace relnav {

// Category ids of the 2D vocabulary. Dummy (distractor) shapes start at kTriangle.
enum Category2D : int {
  kCatRoom = 0,
  kCatRectangle = 1,
  kCatCircle = 2,
  kCatTriangle = 3,
  kCatDiamond = 4,
  kCatCross = 5,
  kCatStar = 6,
  kCatHexagon = 7,
  kCatPentagon = 8,
};
inline constexpr int kNumCategories2D = 9;
inline constexpr int kFirstDummyCategory = kCatTriangle;
inline constexpr int kNumDummyTypes = kNumCategories2D - kFirstDummyCategory;
inline constexpr int kMaxDistractors2D = 500;
// Shape proportions, as fractions of the circumradius.
inline constexpr float kCrossHalfWidth = 0.5f;
inline constexpr float kStarInnerRadius = 0.5f;

const Vocabulary& vocabulary_2d();
std::array<uint8_t, 3> category_colour_2d(int category);  // RGB
inline constexpr std::array<uint8_t, 3> kBackground2D = {255, 255, 255};

struct Env2DConfig {
  int width = 128;
  int height = 128;
  int min_distractors = 0;
  int max_distractors = 0;
  // Dummy categories distractors are drawn from, uniformly.
  std::vector<int> dummy_types = {kCatTriangle};
  // Throws std::invalid_argument with a one-line message naming the bad field.
  void validate() const;
};

// "3" (the first three dummy types) or "triangle,star". Throws std::invalid_argument.
std::vector<int> parse_dummy_types(const std::string& spec);

enum class Side : int { kLeft = 0, kRight = 1, kNone = 2 };

struct Shape2D {
  int category = 0;
  Side side = Side::kNone;   // the half a task shape belongs to; kNone for distractors
  float cx = 0, cy = 0;      // centre, pixels
  Box2 box;                  // geometric extent, pixels (may extend past the image)
  float radius = 0;          // circles and polygons: circumradius
  float rotation = 0;        // polygons, radians
};

struct Scene2D {
  int width = 0, height = 0;
  // Draw order: plane left, plane right, circle left, circle right, distractors.
  std::vector<Shape2D> shapes;
  Side above_side = Side::kLeft;  // the side whose circle is above its plane
  EdgeType goal_relation = EdgeType::kAbove;
  int correct_action() const;     // 0 = left, 1 = right
  int num_distractors() const { return static_cast<int>(shapes.size()) - 4; }
};

// Fills `out` (reusing its storage) from the rng.
void generate_scene_2d(const Env2DConfig& cfg, Rng* rng, Scene2D* out);

// Scene graph: room node 0, then one node per shape in draw order; room->node
// contains edges, then object->plane above/below edges from relation_2d().
void build_graph_2d(const Scene2D& scene, SceneGraph* out);

// Polygon outline of a dummy shape in pixels.
void dummy_polygon(const Shape2D& s, std::vector<std::array<float, 2>>* pts);
// Unit-circumradius points (x right, y down) rotated, scaled and moved onto `s`.
void place_unit_points(const Shape2D& s, const std::array<float, 2>* unit, size_t n, std::array<float, 2>* out);

}  // namespace relnav
