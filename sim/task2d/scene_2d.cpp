#include "sim/task2d/scene_2d.h"

#include "sim/base/printable.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace relnav {

const Vocabulary& vocabulary_2d() {
  static const Vocabulary v{{"room", "rectangle", "circle", "triangle", "diamond", "cross", "star",
                             "hexagon", "pentagon"}};
  return v;
}

std::array<uint8_t, 3> category_colour_2d(int category) {
  static const std::array<uint8_t, 3> kColours[kNumCategories2D] = {
      {255, 255, 255},  // room (background)
      {40, 90, 200},    // rectangle: blue
      {220, 40, 40},    // circle: red
      {40, 160, 60},    // triangle: green
      {230, 150, 20},   // diamond: orange
      {140, 60, 170},   // cross: purple
      {20, 170, 170},   // star: teal
      {110, 110, 110},  // hexagon: grey
      {160, 100, 50},   // pentagon: brown
  };
  if (category < 0 || category >= kNumCategories2D)
    throw std::out_of_range("2D category " + std::to_string(category));
  return kColours[category];
}

void Env2DConfig::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (width < 32 || width > 4096 || height < 32 || height > 4096)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) +
         " outside 32..4096");
  if (min_distractors < 0 || max_distractors < 0)
    fail("distractor counts must not be negative");
  if (min_distractors > max_distractors)
    fail("distractor range " + std::to_string(min_distractors) + ":" +
         std::to_string(max_distractors) + " has MIN > MAX");
  if (max_distractors > kMaxDistractors2D)
    fail("at most " + std::to_string(kMaxDistractors2D) + " distractors");
  if (dummy_types.empty()) fail("no dummy types");
  for (int t : dummy_types)
    if (t < kFirstDummyCategory || t >= kNumCategories2D)
      fail("category id " + std::to_string(t) + " is not a dummy type");
}

namespace {
bool parse_int(const std::string& s, long* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}
}  // namespace

std::vector<int> parse_dummy_types(const std::string& spec) {
  long n = 0;
  if (parse_int(spec, &n)) {
    if (n < 1 || n > kNumDummyTypes)
      throw std::invalid_argument("--dummy-types " + printable(spec) + ": a count must be 1.." +
                                  std::to_string(kNumDummyTypes));
    std::vector<int> out;
    for (int i = 0; i < n; ++i) out.push_back(kFirstDummyCategory + i);
    return out;
  }
  std::vector<int> out;
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t comma = spec.find(',', start);
    const std::string name = spec.substr(start, comma == std::string::npos ? std::string::npos
                                                                            : comma - start);
    const int id = vocabulary_2d().id(name);
    if (id < kFirstDummyCategory) {
      std::string known;
      for (int c = kFirstDummyCategory; c < kNumCategories2D; ++c)
        known += (known.empty() ? "" : ",") + vocabulary_2d().name(c);
      throw std::invalid_argument("--dummy-types: unknown dummy type '" + printable(name) + "' (known: " +
                                  known + ")");
    }
    if (std::find(out.begin(), out.end(), id) != out.end())
      throw std::invalid_argument("--dummy-types: '" + name + "' is listed twice");
    out.push_back(id);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

int Scene2D::correct_action() const {
  const bool want_above = goal_relation == EdgeType::kAbove;
  const Side s = want_above ? above_side : (above_side == Side::kLeft ? Side::kRight : Side::kLeft);
  return static_cast<int>(s);
}

namespace {

constexpr float kPi = 3.14159265358979f;

Box2 centred_box(float cx, float cy, float hw, float hh) { return {cx - hw, cy - hh, cx + hw, cy + hh}; }

// Unit outline, circumradius 1 (x right, y down).
std::vector<std::array<float, 2>> make_unit_outline(int category) {
  std::vector<std::array<float, 2>> out;
  auto regular = [&out](int n, float phase) {
    for (int i = 0; i < n; ++i) {
      const float a = phase + 2.f * kPi * static_cast<float>(i) / static_cast<float>(n);
      out.push_back({std::cos(a), std::sin(a)});
    }
  };
  switch (category) {
    case kCatTriangle: regular(3, -kPi / 2); break;
    case kCatHexagon: regular(6, 0); break;
    case kCatPentagon: regular(5, -kPi / 2); break;
    case kCatDiamond: out = {{0, -1}, {0.6f, 0}, {0, 1}, {-0.6f, 0}}; break;
    case kCatStar:
      for (int i = 0; i < 10; ++i) {
        const float a = -kPi / 2 + kPi * static_cast<float>(i) / 5.f;
        const float r = (i % 2 == 0) ? 1.f : kStarInnerRadius;
        out.push_back({r * std::cos(a), r * std::sin(a)});
      }
      break;
    case kCatCross: {
      const float w = kCrossHalfWidth;
      out = {{-w, -1}, {w, -1}, {w, -w}, {1, -w}, {1, w}, {w, w},
             {w, 1},   {-w, 1}, {-w, w}, {-1, w}, {-1, -w}, {-w, -w}};
      break;
    }
    default: break;
  }
  return out;
}

// Built once: the trigonometry stays out of the per-step path.
const std::vector<std::array<float, 2>>& unit_outline(int category) {
  static const auto* const kTables = [] {
    auto* t = new std::vector<std::vector<std::array<float, 2>>>();
    for (int c = 0; c < kNumCategories2D; ++c) t->push_back(make_unit_outline(c));
    return t;
  }();
  if (category < kFirstDummyCategory || category >= kNumCategories2D)
    throw std::invalid_argument("category " + std::to_string(category) + " has no outline");
  return (*kTables)[static_cast<size_t>(category)];
}

}  // namespace

void place_unit_points(const Shape2D& s, const std::array<float, 2>* unit, size_t n, std::array<float, 2>* out) {
  const float c = std::cos(s.rotation), sn = std::sin(s.rotation);
  for (size_t i = 0; i < n; ++i) {
    const float x = unit[i][0] * c - unit[i][1] * sn, y = unit[i][0] * sn + unit[i][1] * c;
    out[i] = {s.cx + s.radius * x, s.cy + s.radius * y};
  }
}

void dummy_polygon(const Shape2D& s, std::vector<std::array<float, 2>>* pts) {
  const auto& unit = unit_outline(s.category);
  pts->resize(unit.size());
  place_unit_points(s, unit.data(), unit.size(), pts->data());
}

// Jitter ranges (fractions of the image width W, height H, or S = min(W, H)):
//   half centre x: the half's middle +- 0.04 W
//   plane: width 0.20..0.30 W, height 0.07..0.12 H, centre y 0.42..0.58 H
//   circle: radius 0.045..0.07 S, centre x within +-0.25 plane widths of the
//           plane's centre, vertical gap to the plane 0.03..0.10 H
//   distractor: circumradius 0.05..0.09 S, centre uniform over the image,
//               rotation uniform in [0, 2 pi)
// With these bounds each half's task shapes stay inside that half.
void generate_scene_2d(const Env2DConfig& cfg, Rng* rng, Scene2D* out) {
  const float W = static_cast<float>(cfg.width), H = static_cast<float>(cfg.height);
  const float S = std::min(W, H);
  out->width = cfg.width;
  out->height = cfg.height;
  out->shapes.resize(4);
  out->above_side = rng->bernoulli() ? Side::kLeft : Side::kRight;
  out->goal_relation = rng->bernoulli() ? EdgeType::kAbove : EdgeType::kBelow;

  for (int side = 0; side < 2; ++side) {
    const float hx = (static_cast<float>(side) + 0.5f) * 0.5f * W + rng->uniformf(-0.04f, 0.04f) * W;
    const float pw = rng->uniformf(0.20f, 0.30f) * W, ph = rng->uniformf(0.07f, 0.12f) * H;
    const float py = rng->uniformf(0.42f, 0.58f) * H;
    Shape2D& plane = out->shapes[static_cast<size_t>(side)];
    plane = {};
    plane.category = kCatRectangle;
    plane.side = static_cast<Side>(side);
    plane.cx = hx;
    plane.cy = py;
    plane.box = centred_box(hx, py, 0.5f * pw, 0.5f * ph);

    const float r = rng->uniformf(0.045f, 0.07f) * S;
    const float cx = hx + rng->uniformf(-0.25f, 0.25f) * pw;
    const float gap = rng->uniformf(0.03f, 0.10f) * H;
    const bool above = static_cast<Side>(side) == out->above_side;
    const float cy = above ? plane.box.y0 - gap - r : plane.box.y1 + gap + r;
    Shape2D& circle = out->shapes[static_cast<size_t>(2 + side)];
    circle = {};
    circle.category = kCatCircle;
    circle.side = static_cast<Side>(side);
    circle.cx = cx;
    circle.cy = cy;
    circle.radius = r;
    circle.box = centred_box(cx, cy, r, r);
  }

  const int n = static_cast<int>(rng->uniform_int(cfg.min_distractors, cfg.max_distractors));
  const int ntypes = static_cast<int>(cfg.dummy_types.size());
  thread_local std::vector<std::array<float, 2>> outline;
  for (int i = 0; i < n; ++i) {
    Shape2D d;
    d.category = cfg.dummy_types[static_cast<size_t>(rng->uniform_int(0, ntypes - 1))];
    d.radius = rng->uniformf(0.05f, 0.09f) * S;
    d.cx = rng->uniformf(0.f, W);
    d.cy = rng->uniformf(0.f, H);
    d.rotation = rng->uniformf(0.f, 2.f * kPi);
    dummy_polygon(d, &outline);
    Box2 b{outline[0][0], outline[0][1], outline[0][0], outline[0][1]};
    for (const auto& p : outline) {
      b.x0 = std::min(b.x0, p[0]);
      b.y0 = std::min(b.y0, p[1]);
      b.x1 = std::max(b.x1, p[0]);
      b.y1 = std::max(b.y1, p[1]);
    }
    d.box = b;
    out->shapes.push_back(d);
  }
}

void build_graph_2d(const Scene2D& scene, SceneGraph* g) {
  g->clear();
  const float W = static_cast<float>(scene.width), H = static_cast<float>(scene.height);
  Node room;
  room.type = NodeType::kRoom;
  room.category = kCatRoom;
  room.position = {0.5f, 0.5f, 0.f};
  room.size = {1.f, 1.f, 0.f};
  g->add_node(room);
  for (const Shape2D& s : scene.shapes) {
    Node n;
    n.type = s.category == kCatRectangle ? NodeType::kPlane : NodeType::kObject;
    n.category = s.category;
    n.position = {s.cx / W, s.cy / H, 0.f};
    n.size = {(s.box.x1 - s.box.x0) / W, (s.box.y1 - s.box.y0) / H, 0.f};
    const int id = g->add_node(n);
    g->add_edge(0, id, EdgeType::kContains);
  }
  int planes[2] = {-1, -1};
  int num_planes = 0;
  for (size_t i = 0; i < scene.shapes.size() && num_planes < 2; ++i)
    if (scene.shapes[i].category == kCatRectangle) planes[num_planes++] = static_cast<int>(i);
  for (size_t o = 0; o < scene.shapes.size(); ++o) {
    if (scene.shapes[o].category == kCatRectangle) continue;
    for (int k = 0; k < num_planes; ++k) {
      const size_t p = static_cast<size_t>(planes[k]);
      const Relation2D r = relation_2d(scene.shapes[o].box, scene.shapes[p].box);
      if (r == Relation2D::kNone) continue;
      g->add_edge(static_cast<int>(o) + 1, static_cast<int>(p) + 1,
                  r == Relation2D::kAbove ? EdgeType::kAbove : EdgeType::kBelow);
    }
  }
}

}  // namespace relnav
