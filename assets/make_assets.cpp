// Writes the 3D world's authored assets: one OBJ + MTL per asset and
// catalog.json. The output is committed under assets/; a test reruns this tool
// into a temporary folder and compares byte for byte, so edit the geometry
// here and regenerate with
//   build/assets/relnav_make_assets assets
//
// Conventions: metres, +z up, +x the asset's right, -y its front (open sides
// face -y), origin at the centre of the footprint with z = 0 at the bottom
// (the floor panel is the exception: its top face is at z = 0).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

using json = nlohmann::ordered_json;
using V3 = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 normalised(const V3& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return n > 0 ? V3{v[0] / n, v[1] / n, v[2] / n} : V3{0, 0, 1};
}

// Four decimals (0.1 mm) everywhere, so the files do not depend on the last
// bits of sin/cos; -0 is written as 0 so mirrored values print alike.
double round4(double v) {
  const double r = std::round(v * 1e4) / 1e4;
  return r == 0.0 ? 0.0 : r;
}
std::string fmt4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", round4(v));
  return buf;
}

struct Material {
  std::string name;
  V3 colour;  // linear RGB
};

// Triangles of one material; vertices are not shared between faces that
// should look creased, so the written normals give the intended shading.
struct Part {
  std::string name;
  std::string material;
  std::vector<V3> pos, nrm;
  std::vector<std::array<uint32_t, 3>> tris;

  uint32_t vertex(const V3& p, const V3& n) {
    pos.push_back(p);
    nrm.push_back(n);
    return static_cast<uint32_t>(pos.size() - 1);
  }
};

// Corner i of a hexahedron has bits (x, y, z) = (i & 1, i & 2, i & 4), as for
// an axis-aligned box; each face lists its corners counter-clockwise seen from
// outside. Faces must be planar.
void add_hexahedron(Part& part, const std::array<V3, 8>& c) {
  static constexpr int kFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : kFaces) {
    const V3 n = normalised(cross(sub(c[f[1]], c[f[0]]), sub(c[f[2]], c[f[0]])));
    uint32_t v[4];
    for (int k = 0; k < 4; ++k) v[k] = part.vertex(c[f[k]], n);
    part.tris.push_back({v[0], v[1], v[2]});
    part.tris.push_back({v[0], v[2], v[3]});
  }
}

void add_box(Part& part, const V3& lo, const V3& hi) {
  std::array<V3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[i] = {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]};
  add_hexahedron(part, c);
}

// Surface of revolution about the z axis. `profile` is (radius, z), walked so
// that the outside lies to its right: from the bottom centre outwards, up the
// outer wall, and (for open vessels) back down the inner wall. Each profile
// segment gets its own ring of vertices: smooth around the axis, creased
// along the profile, which is what a low-poly vessel should look like.
void add_revolved(Part& part, const std::vector<std::array<double, 2>>& profile, int segments) {
  std::vector<double> cs(segments), sn(segments);
  for (int j = 0; j < segments; ++j) {
    const double a = 2 * kPi * j / segments;
    cs[j] = std::cos(a);
    sn[j] = std::sin(a);
  }
  auto at = [&](const std::array<double, 2>& p, int j) {
    return V3{p[0] * cs[j], p[0] * sn[j], p[1]};
  };
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const auto& a = profile[i];
    const auto& b = profile[i + 1];
    if (a[0] == 0 && b[0] == 0) continue;
    // Outward normal in the (r, z) plane: the profile direction turned right.
    const double dr = b[0] - a[0], dz = b[1] - a[1];
    const double len = std::hypot(dr, dz);
    const double nr = dz / len, nz = -dr / len;
    std::vector<uint32_t> ra(segments), rb(segments);
    for (int j = 0; j < segments; ++j) {
      const V3 n{nr * cs[j], nr * sn[j], nz};
      ra[j] = part.vertex(at(a, j), n);
      rb[j] = part.vertex(at(b, j), n);
    }
    for (int j = 0; j < segments; ++j) {
      const int k = (j + 1) % segments;
      if (a[0] != 0) part.tris.push_back({ra[j], ra[k], rb[k]});
      if (b[0] != 0) part.tris.push_back({ra[j], rb[k], rb[j]});
    }
  }
}

struct Box {
  V3 lo, hi;
};

struct Region {
  std::string name;
  std::string relation;
  Box box;
};

struct Asset {
  std::string name;
  std::string kind;  // furniture | object | structure
  std::string description;
  std::vector<Material> materials;
  std::vector<Part> parts;
  double mass = 0;
  std::string collision = "boxes";  // boxes | hull | box | cylinder | sphere
  std::vector<Box> collision_boxes;
  std::vector<Region> cavities, supports;

  Part& part(const std::string& part_name, const std::string& material) {
    parts.push_back({part_name, material, {}, {}, {}});
    return parts.back();
  }
  // Furniture and structures: each box is drawn and is one collision box.
  void solid(const std::string& part_name, const std::string& material, const V3& lo,
             const V3& hi) {
    add_box(part(part_name, material), lo, hi);
    collision_boxes.push_back({lo, hi});
  }
  Box bounds() const {
    Box b{{1e9, 1e9, 1e9}, {-1e9, -1e9, -1e9}};
    for (const auto& p : parts)
      for (const auto& v : p.pos)
        for (int k = 0; k < 3; ++k) {
          b.lo[k] = std::min(b.lo[k], v[k]);
          b.hi[k] = std::max(b.hi[k], v[k]);
        }
    return b;
  }
  // Objects are modelled roughly in place and then moved so that the origin
  // is exactly the footprint centre on the floor.
  void recentre() {
    const Box b = bounds();
    const V3 shift{-0.5 * (b.lo[0] + b.hi[0]), -0.5 * (b.lo[1] + b.hi[1]), -b.lo[2]};
    for (auto& p : parts)
      for (auto& v : p.pos)
        for (int k = 0; k < 3; ++k) v[k] += shift[k];
  }
};

// ---------------------------------------------------------------- furniture

constexpr double kBoard = 0.02;  // board thickness
constexpr double kBack = 0.01;   // back panel thickness

Asset make_shelf() {
  Asset a;
  a.name = "shelf";
  a.kind = "furniture";
  a.description = "open bookshelf, three levels, open front";
  a.materials = {{"shelf_frame", {0.55, 0.35, 0.18}},
                 {"shelf_board", {0.66, 0.46, 0.26}},
                 {"shelf_back", {0.42, 0.26, 0.13}}};
  const double hw = 0.40, hd = 0.175, h = 1.20;
  const double in = hw - kBoard;  // inner half width
  const double back_in = hd - kBack;
  a.solid("side_left", "shelf_frame", {-hw, -hd, 0}, {-in, hd, h - kBoard});
  a.solid("side_right", "shelf_frame", {in, -hd, 0}, {hw, hd, h - kBoard});
  a.solid("top", "shelf_frame", {-hw, -hd, h - kBoard}, {hw, hd, h});
  a.solid("back", "shelf_back", {-in, back_in, 0}, {in, hd, h - kBoard});
  // Board bottoms; the top board's underside closes the last level.
  const double boards[] = {0.0, 0.40, 0.79};
  const char* names[] = {"board_bottom", "board_1", "board_2"};
  for (int i = 0; i < 3; ++i)
    a.solid(names[i], "shelf_board", {-in, -hd, boards[i]}, {in, back_in, boards[i] + kBoard});
  for (int i = 0; i < 3; ++i) {
    const double floor = boards[i] + kBoard;
    const double ceil = i + 1 < 3 ? boards[i + 1] : h - kBoard;
    a.cavities.push_back(
        {"level_" + std::to_string(i), "inside", {{-in, -hd, floor}, {in, back_in, ceil}}});
    a.supports.push_back({names[i], "inside", {{-in, -hd, floor}, {in, back_in, floor}}});
  }
  a.supports.push_back({"top", "on_top", {{-hw, -hd, h}, {hw, hd, h}}});
  return a;
}

// An open-fronted carcass: two sides, a top `top` thick, a bottom board, a
// back panel, and inner boards with their undersides at `boards` (ascending).
// The free space between bottom, boards and top is one cavity each, named
// `cavities` in order; their floors are supports ("bottom", then "board" for
// one inner board), and the top is the on-top surface.
struct Carcass {
  double hw, hd, h, top;
  std::vector<double> boards;
  std::vector<std::string> cavities;
  std::string body, top_material, back, board_material;
};

void add_carcass(Asset& a, const Carcass& c) {
  const double in = c.hw - kBoard, back_in = c.hd - kBack, under_top = c.h - c.top;
  a.solid("side_left", c.body, {-c.hw, -c.hd, 0}, {-in, c.hd, under_top});
  a.solid("side_right", c.body, {in, -c.hd, 0}, {c.hw, c.hd, under_top});
  a.solid("top", c.top_material, {-c.hw, -c.hd, under_top}, {c.hw, c.hd, c.h});
  a.solid("bottom", c.body, {-in, -c.hd, 0}, {in, back_in, kBoard});
  a.solid("back", c.back, {-in, back_in, 0}, {in, c.hd, under_top});
  for (double b : c.boards) a.solid("board", c.board_material, {-in, -c.hd, b}, {in, back_in, b + kBoard});
  std::vector<double> floors{kBoard}, ceilings;
  for (double b : c.boards) ceilings.push_back(b), floors.push_back(b + kBoard);
  ceilings.push_back(under_top);
  for (size_t i = 0; i < floors.size(); ++i)
    a.cavities.push_back({c.cavities.at(i), "inside", {{-in, -c.hd, floors[i]}, {in, back_in, ceilings[i]}}});
  for (size_t i = 0; i < floors.size(); ++i)
    a.supports.push_back({i == 0 ? "bottom" : "board", "inside", {{-in, -c.hd, floors[i]}, {in, back_in, floors[i]}}});
  a.supports.push_back({"top", "on_top", {{-c.hw, -c.hd, c.h}, {c.hw, c.hd, c.h}}});
}

Asset make_cabinet() {
  Asset a;
  a.name = "cabinet";
  a.kind = "furniture";
  a.description = "low cabinet, open front, one inner board";
  a.materials = {{"cabinet_body", {0.33, 0.43, 0.55}},
                 {"cabinet_board", {0.48, 0.58, 0.68}},
                 {"cabinet_back", {0.25, 0.32, 0.42}}};
  add_carcass(a, {0.40, 0.225, 0.80, kBoard, {0.39}, {"lower", "upper"}, "cabinet_body", "cabinet_body",
                  "cabinet_back", "cabinet_board"});
  return a;
}

Asset make_table() {
  Asset a;
  a.name = "table";
  a.kind = "furniture";
  a.description = "table, top on four legs";
  a.materials = {{"table_top", {0.30, 0.19, 0.11}}, {"table_leg", {0.18, 0.12, 0.07}}};
  const double hw = 0.50, hd = 0.30, h = 0.72, top = 0.03;
  const double leg = 0.05, inset = 0.03;
  const double under = h - top;
  a.solid("top", "table_top", {-hw, -hd, under}, {hw, hd, h});
  const double lx0 = hw - inset - leg, lx1 = hw - inset;  // leg span in |x|
  const double ly0 = hd - inset - leg, ly1 = hd - inset;
  a.solid("leg_front_left", "table_leg", {-lx1, -ly1, 0}, {-lx0, -ly0, under});
  a.solid("leg_front_right", "table_leg", {lx0, -ly1, 0}, {lx1, -ly0, under});
  a.solid("leg_back_left", "table_leg", {-lx1, ly0, 0}, {-lx0, ly1, under});
  a.solid("leg_back_right", "table_leg", {lx0, ly0, 0}, {lx1, ly1, under});
  // Between the legs' inner faces in x, as deep as the legs reach in y.
  a.cavities.push_back({"under", "under", {{-lx0, -ly1, 0}, {lx0, ly1, under}}});
  a.supports.push_back({"top", "on_top", {{-hw, -hd, h}, {hw, hd, h}}});
  return a;
}

// The furniture of homes (the exploratory task), each offering the
// relations its shape allows.

Asset make_counter() {
  Asset a;
  a.name = "counter";
  a.kind = "furniture";
  a.description = "kitchen counter, open front, one inner board, stone top";
  a.materials = {{"counter_body", {0.62, 0.80, 0.74}},
                 {"counter_top", {0.22, 0.22, 0.24}},
                 {"counter_back", {0.45, 0.60, 0.55}}};
  add_carcass(a, {0.80, 0.30, 0.90, 0.04, {0.44}, {"lower", "upper"}, "counter_body", "counter_top", "counter_back",
                  "counter_body"});
  return a;
}

Asset make_bed() {
  Asset a;
  a.name = "bed";
  a.kind = "furniture";
  a.description = "bed, mattress on a frame on four legs, headboard at the back";
  a.materials = {{"bed_frame", {0.30, 0.42, 0.30}},
                 {"bed_mattress", {0.70, 0.78, 0.97}},
                 {"bed_leg", {0.30, 0.20, 0.13}}};
  const double hw = 0.70, hd = 1.00, under = 0.28, frame = 0.05, mattress = 0.20, board = 0.05;
  const double leg = 0.06, top = under + frame + mattress;
  a.solid("frame", "bed_frame", {-hw, -hd, under}, {hw, hd - board, under + frame});
  a.solid("mattress", "bed_mattress", {-hw + 0.02, -hd + 0.02, under + frame}, {hw - 0.02, hd - board, top});
  a.solid("headboard", "bed_frame", {-hw, hd - board, 0}, {hw, hd, 0.95});
  const double lx0 = hw - leg, ly0 = hd - board - leg;
  a.solid("leg_front_left", "bed_leg", {-hw, -hd, 0}, {-lx0, -hd + leg, under});
  a.solid("leg_front_right", "bed_leg", {lx0, -hd, 0}, {hw, -hd + leg, under});
  a.solid("leg_back_left", "bed_leg", {-hw, ly0, 0}, {-lx0, hd - board, under});
  a.solid("leg_back_right", "bed_leg", {lx0, ly0, 0}, {hw, hd - board, under});
  a.cavities.push_back({"under", "under", {{-lx0, -hd, 0}, {lx0, ly0, under}}});
  a.supports.push_back({"mattress", "on_top", {{-hw + 0.02, -hd + 0.02, top}, {hw - 0.02, hd - board, top}}});
  return a;
}

Asset make_sofa() {
  Asset a;
  a.name = "sofa";
  a.kind = "furniture";
  a.description = "sofa on a plinth, seat between two arms, back at the back; nothing fits under it";
  a.materials = {{"sofa_cover", {0.55, 0.16, 0.14}}, {"sofa_seat", {0.66, 0.22, 0.19}}};
  const double hw = 0.90, hd = 0.42, seat = 0.45, cushion = 0.08, back = 0.18, arm = 0.14;
  a.solid("base", "sofa_cover", {-hw, -hd, 0}, {hw, hd, seat - cushion});
  a.solid("seat", "sofa_seat", {-hw + arm, -hd, seat - cushion}, {hw - arm, hd - back, seat});
  a.solid("back", "sofa_cover", {-hw, hd - back, seat - cushion}, {hw, hd, 0.85});
  a.solid("arm_left", "sofa_cover", {-hw, -hd, seat - cushion}, {-hw + arm, hd - back, 0.62});
  a.solid("arm_right", "sofa_cover", {hw - arm, -hd, seat - cushion}, {hw, hd - back, 0.62});
  a.supports.push_back({"seat", "on_top", {{-hw + arm, -hd, seat}, {hw - arm, hd - back, seat}}});
  return a;
}

Asset make_nightstand() {
  Asset a;
  a.name = "nightstand";
  a.kind = "furniture";
  a.description = "nightstand, one open compartment";
  a.materials = {{"nightstand_body", {0.62, 0.52, 0.36}}, {"nightstand_back", {0.48, 0.40, 0.27}}};
  add_carcass(a, {0.25, 0.20, 0.55, kBoard, {}, {"compartment"}, "nightstand_body", "nightstand_body",
                  "nightstand_back", ""});
  return a;
}

// Unit panels; the world scales them to size.
Asset make_wall() {
  Asset a;
  a.name = "wall";
  a.kind = "structure";
  a.description = "unit wall block, scaled by the world to length x thickness x height";
  a.materials = {{"wall", {0.88, 0.86, 0.80}}};
  a.solid("wall", "wall", {-0.5, -0.5, 0}, {0.5, 0.5, 1});
  return a;
}

Asset make_floor() {
  Asset a;
  a.name = "floor";
  a.kind = "structure";
  a.description = "unit floor slab, top face at z = 0, scaled by the world";
  a.materials = {{"floor", {0.47, 0.46, 0.44}}};
  a.solid("floor", "floor", {-0.5, -0.5, -1}, {0.5, 0.5, 0});
  return a;
}

// ---------------------------------------------------------------- objects

Asset object(const std::string& name, const std::string& description, double mass,
             const std::string& collision) {
  Asset a;
  a.name = name;
  a.kind = "object";
  a.description = description;
  a.mass = mass;
  a.collision = collision;
  return a;
}

Asset make_bowl() {
  Asset a = object("bowl", "round bowl, 16 cm wide", 0.35, "hull");
  a.materials = {{"bowl", {0.12, 0.42, 0.85}}};
  add_revolved(a.part("bowl", "bowl"),
               {{0, 0},
                {0.045, 0},
                {0.066, 0.022},
                {0.078, 0.048},
                {0.08, 0.07},
                {0.074, 0.07},
                {0.071, 0.048},
                {0.06, 0.026},
                {0.04, 0.008},
                {0, 0.008}},
               20);
  a.recentre();
  return a;
}

Asset make_cup() {
  Asset a = object("cup", "mug with a handle, 8 cm wide, 10 cm tall", 0.25, "hull");
  a.materials = {{"cup", {0.95, 0.78, 0.08}}};
  Part& p = a.part("cup", "cup");
  const double r = 0.034;
  add_revolved(
      p, {{0, 0}, {0.03, 0}, {r, 0.006}, {r, 0.10}, {0.031, 0.10}, {0.031, 0.006}, {0, 0.006}}, 20);
  // Handle: a C of three bars on the +x side.
  const double t = 0.008, hy = 0.006;
  add_box(p, {r - 0.002, -hy, 0.075}, {r + 0.012, hy, 0.075 + t});
  add_box(p, {r - 0.002, -hy, 0.025}, {r + 0.012, hy, 0.025 + t});
  add_box(p, {r + 0.012 - t, -hy, 0.025 + t}, {r + 0.012, hy, 0.075});
  a.recentre();
  return a;
}

Asset make_apple() {
  Asset a = object("apple", "apple with a stem, 8 cm", 0.18, "hull");
  a.materials = {{"apple_skin", {0.80, 0.07, 0.05}}, {"apple_stem", {0.33, 0.20, 0.05}}};
  // A slightly flattened sphere with a dimple round the stem.
  std::vector<std::array<double, 2>> prof = {{0, 0.004}};
  const int steps = 10;
  for (int i = 1; i < steps; ++i) {
    const double t = kPi * i / steps;
    prof.push_back({0.04 * std::sin(t), 0.036 * (1 - std::cos(t))});
  }
  prof.push_back({0, 0.066});
  add_revolved(a.part("skin", "apple_skin"), prof, 16);
  add_revolved(a.part("stem", "apple_stem"),
               {{0, 0.064}, {0.003, 0.064}, {0.003, 0.082}, {0, 0.082}}, 8);
  a.recentre();
  return a;
}

Asset make_bottle() {
  Asset a = object("bottle", "bottle with a cap, 7 cm wide, 25 cm tall", 0.6, "cylinder");
  a.materials = {{"bottle_glass", {0.08, 0.55, 0.22}}, {"bottle_cap", {0.93, 0.93, 0.93}}};
  add_revolved(
      a.part("body", "bottle_glass"),
      {{0, 0}, {0.035, 0}, {0.035, 0.165}, {0.03, 0.19}, {0.015, 0.21}, {0.013, 0.226}, {0, 0.226}},
      20);
  add_revolved(a.part("cap", "bottle_cap"), {{0, 0.224}, {0.015, 0.224}, {0.015, 0.25}, {0, 0.25}},
               20);
  a.recentre();
  return a;
}

Asset make_box() {
  Asset a = object("box", "cardboard box, 15 cm", 0.3, "box");
  a.materials = {{"box_card", {0.95, 0.50, 0.10}}, {"box_tape", {0.86, 0.80, 0.62}}};
  const double s = 0.075;
  add_box(a.part("card", "box_card"), {-s, -s, 0}, {s, s, 0.15});
  // Tape over the lid seam; thin enough to leave the box a plain box.
  add_box(a.part("tape", "box_tape"), {-s, -0.02, 0.15}, {s, 0.02, 0.1515});
  a.recentre();
  return a;
}

Asset make_book() {
  Asset a = object("book", "closed book lying flat, 16 x 23 x 3 cm", 0.4, "box");
  a.materials = {{"book_cover", {0.50, 0.14, 0.60}}, {"book_pages", {0.95, 0.93, 0.84}}};
  const double hx = 0.08, hy = 0.115, h = 0.03, c = 0.003;
  Part& cover = a.part("cover", "book_cover");
  add_box(cover, {-hx, -hy, 0}, {hx, hy, c});
  add_box(cover, {-hx, -hy, h - c}, {hx, hy, h});
  add_box(cover, {-hx, -hy, c}, {-hx + c, hy, h - c});  // spine on the left
  add_box(a.part("pages", "book_pages"), {-hx + c, -hy + 0.002, c},
          {hx - 0.002, hy - 0.002, h - c});
  a.recentre();
  return a;
}

Asset make_shoe() {
  Asset a = object("shoe", "trainer, toe towards -y, 28 x 10 x 11 cm", 0.35, "hull");
  a.materials = {{"shoe_upper", {0.12, 0.14, 0.32}}, {"shoe_sole", {0.90, 0.90, 0.88}}};
  const double hx = 0.05, hy = 0.14, sole = 0.02;
  add_box(a.part("sole", "shoe_sole"), {-hx, -hy, 0}, {hx, hy, sole});
  // Upper: low at the toe, rising to the ankle; planar faces throughout.
  const double ux = 0.045, toe_y = -0.132, toe_top_y = -0.095, back_y = 0.135;
  const double toe_z = 0.055, ankle_z = 0.11;
  std::array<V3, 8> c = {V3{-ux, toe_y, sole},      V3{ux, toe_y, sole},
                         V3{-ux, back_y, sole},     V3{ux, back_y, sole},
                         V3{-ux, toe_top_y, toe_z}, V3{ux, toe_top_y, toe_z},
                         V3{-ux, back_y, ankle_z},  V3{ux, back_y, ankle_z}};
  add_hexahedron(a.part("upper", "shoe_upper"), c);
  a.recentre();
  return a;
}

// ---------------------------------------------------------------- output

std::string obj_text(const Asset& a) {
  std::string s = "# relnav asset \"" + a.name + "\": " + a.description +
                  "\n# generated by relnav_make_assets (assets/make_assets.cpp); do not edit\n" +
                  "mtllib " + a.name + ".mtl\no " + a.name + "\n";
  for (const auto& p : a.parts)
    for (const auto& v : p.pos) s += "v " + fmt4(v[0]) + " " + fmt4(v[1]) + " " + fmt4(v[2]) + "\n";
  for (const auto& p : a.parts)
    for (const auto& n : p.nrm)
      s += "vn " + fmt4(n[0]) + " " + fmt4(n[1]) + " " + fmt4(n[2]) + "\n";
  size_t base = 1;  // OBJ indices are 1-based and global
  for (const auto& p : a.parts) {
    s += "g " + p.name + "\nusemtl " + p.material + "\n";
    for (const auto& t : p.tris) {
      s += "f";
      for (uint32_t i : t) {
        const std::string k = std::to_string(base + i);
        s += " " + k + "//" + k;
      }
      s += "\n";
    }
    base += p.pos.size();
  }
  return s;
}

std::string mtl_text(const Asset& a) {
  std::string s = "# materials of relnav asset \"" + a.name + "\"; generated, do not edit\n";
  for (const auto& m : a.materials)
    s += "\nnewmtl " + m.name + "\nKa 0.0000 0.0000 0.0000\nKd " + fmt4(m.colour[0]) + " " +
         fmt4(m.colour[1]) + " " + fmt4(m.colour[2]) +
         "\nKs 0.0000 0.0000 0.0000\nd 1.0000\nillum 1\n";
  return s;
}

json vec(const V3& v) { return json::array({round4(v[0]), round4(v[1]), round4(v[2])}); }
json box_json(const Box& b) { return json{{"min", vec(b.lo)}, {"max", vec(b.hi)}}; }
json regions_json(const std::vector<Region>& rs) {
  json out = json::array();
  for (const auto& r : rs) {
    json j = box_json(r.box);
    out.push_back(
        json{{"name", r.name}, {"relation", r.relation}, {"min", j["min"]}, {"max", j["max"]}});
  }
  return out;
}

json catalog_entry(const Asset& a) {
  json e{{"name", a.name}, {"kind", a.kind}, {"mesh", a.name + ".obj"}, {"mass", round4(a.mass)}};
  const Box b = a.bounds();
  const V3 centre{0.5 * (b.lo[0] + b.hi[0]), 0.5 * (b.lo[1] + b.hi[1]), 0.5 * (b.lo[2] + b.hi[2])};
  const V3 size = sub(b.hi, b.lo);
  json c{{"type", a.collision}};
  if (a.collision == "boxes") {
    c["boxes"] = json::array();
    for (const auto& bx : a.collision_boxes) c["boxes"].push_back(box_json(bx));
  } else if (a.collision == "box") {
    c["size"] = vec(size);
    c["centre"] = vec(centre);
  } else if (a.collision == "cylinder") {  // axis along z
    c["radius"] = round4(0.5 * std::max(size[0], size[1]));
    c["height"] = round4(size[2]);
    c["centre"] = vec(centre);
  } else if (a.collision == "sphere") {
    c["radius"] = round4(0.5 * std::max({size[0], size[1], size[2]}));
    c["centre"] = vec(centre);
  }
  e["collision"] = c;
  if (a.kind == "furniture") {
    e["cavities"] = regions_json(a.cavities);
    e["supports"] = regions_json(a.supports);
  }
  return e;
}

// Small values on one line, larger ones spread out: readable and stable.
std::string inline_json(const json& j) {
  if (j.is_array()) {
    std::string s = "[";
    for (size_t i = 0; i < j.size(); ++i) s += (i ? ", " : "") + inline_json(j[i]);
    return s + "]";
  }
  if (j.is_object()) {
    std::string s = "{";
    bool first = true;
    for (const auto& [k, v] : j.items()) {
      s += (first ? "" : ", ") + json(k).dump() + ": " + inline_json(v);
      first = false;
    }
    return s + "}";
  }
  return j.dump();
}

std::string pretty_json(const json& j, int indent) {
  const std::string flat = inline_json(j);
  if (flat.size() + indent <= 120 || !(j.is_array() || j.is_object())) return flat;
  const std::string pad(indent + 2, ' ');
  std::string s = j.is_array() ? "[\n" : "{\n";
  size_t i = 0;
  for (const auto& [k, v] : j.items()) {
    s += pad + (j.is_object() ? json(k).dump() + ": " : "") + pretty_json(v, indent + 2);
    s += ++i < j.size() ? ",\n" : "\n";
  }
  return s + std::string(indent, ' ') + (j.is_array() ? "]" : "}");
}

bool write(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) std::cerr << "relnav_make_assets: error: cannot write " << path << "\n";
  return static_cast<bool>(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr
        << "usage: relnav_make_assets OUT_DIR   (writes the OBJ, MTL and catalog.json files)\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::vector<Asset> assets = {make_shelf(), make_cabinet(), make_table(),  make_wall(),
                                     make_floor(), make_bowl(),    make_cup(),    make_apple(),
                                     make_box(),   make_book(),    make_bottle(), make_shoe(),
                                     // The homes' furniture after the directed task's: its catalog entries stay first.
                                     make_counter(), make_bed(), make_sofa(), make_nightstand()};
  json catalog{{"format", "relnav-assets-1"},
               {"conventions",
                "metres; +z up; +x is the asset's right, -y its front; origin at the footprint "
                "centre, z = 0 at the bottom (floor: at the top face)"},
               {"assets", json::array()}};
  bool ok = true;
  for (const auto& a : assets) {
    ok = write(dir + "/" + a.name + ".obj", obj_text(a)) && ok;
    ok = write(dir + "/" + a.name + ".mtl", mtl_text(a)) && ok;
    catalog["assets"].push_back(catalog_entry(a));
  }
  ok = write(dir + "/catalog.json", pretty_json(catalog, 0) + "\n") && ok;
  return ok ? 0 : 1;
}
