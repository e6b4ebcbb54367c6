#include "sim/asset/asset_catalog.h"
#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace relnav {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const fs::path kAssets = RELNAV_SOURCE_ASSETS_DIR;

// Loaded once: every test below reads the committed catalog.
const AssetCatalog& catalog() {
  static const AssetCatalog cat = load_asset_catalog(kAssets / "catalog.json");
  return cat;
}

Vec3f extent(const Box3& b) {
  return {b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]};
}

// Positive-volume overlap; boxes sharing a face do not intersect.
bool intersects(const Box3& a, const Box3& b, float eps = 1e-5f) {
  for (int k = 0; k < 3; ++k)
    if (std::min(a.max[k], b.max[k]) - std::max(a.min[k], b.min[k]) <= eps) return false;
  return true;
}

bool within(const Box3& inner, const Box3& outer, float eps = 1e-4f) {
  for (int k = 0; k < 3; ++k)
    if (inner.min[k] < outer.min[k] - eps || inner.max[k] > outer.max[k] + eps) return false;
  return true;
}

TEST(AssetCatalog, LoadsEveryAsset) {
  const std::map<std::string, AssetKind> want = {
      {"shelf", AssetKind::kFurniture}, {"cabinet", AssetKind::kFurniture},
      {"table", AssetKind::kFurniture}, {"wall", AssetKind::kStructure},
      {"floor", AssetKind::kStructure}, {"bowl", AssetKind::kObject},
      {"cup", AssetKind::kObject},      {"apple", AssetKind::kObject},
      {"box", AssetKind::kObject},      {"bottle", AssetKind::kObject},
      {"book", AssetKind::kObject},     {"shoe", AssetKind::kObject},
      {"counter", AssetKind::kFurniture}, {"bed", AssetKind::kFurniture},
      {"sofa", AssetKind::kFurniture},  {"nightstand", AssetKind::kFurniture}};
  ASSERT_EQ(catalog().assets.size(), want.size());
  for (const auto& [name, kind] : want) {
    const Asset* a = catalog().find(name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->kind, kind) << name;
    EXPECT_EQ(a->mesh.name, name);
  }
  EXPECT_EQ(catalog().find("piano"), nullptr);
  EXPECT_THROW(catalog().at("piano"), std::out_of_range);
}

TEST(AssetCatalog, MeshesHaveTrianglesUnitNormalsAndOutwardWinding) {
  for (const Asset& a : catalog().assets) {
    SCOPED_TRACE(a.name);
    ASSERT_FALSE(a.mesh.parts.empty());
    EXPECT_GT(a.mesh.triangle_count(), 0u);
    // Closed solids: the renderer culls their back faces.
    EXPECT_TRUE(a.mesh.closed);
    EXPECT_TRUE(is_closed_solid(a.mesh));
    for (const MeshPart& p : a.mesh.parts) {
      SCOPED_TRACE(p.material);
      ASSERT_EQ(p.normals.size(), p.positions.size());
      ASSERT_EQ(p.indices.size() % 3, 0u);
      ASSERT_FALSE(p.indices.empty());
      for (const Vec3f& n : p.normals)
        EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.f, 1e-4f);
      for (float c : p.colour) {
        EXPECT_GE(c, 0.f);
        EXPECT_LE(c, 1.f);
      }
      // Counter-clockwise seen from outside: the face normal agrees with the
      // vertex normals (the renderer may cull back faces).
      for (size_t t = 0; t < p.indices.size(); t += 3) {
        ASSERT_LT(p.indices[t + 2], p.positions.size());
        const Vec3f& v0 = p.positions[p.indices[t]];
        const Vec3f& v1 = p.positions[p.indices[t + 1]];
        const Vec3f& v2 = p.positions[p.indices[t + 2]];
        const Vec3f e1{v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2]};
        const Vec3f e2{v2[0] - v0[0], v2[1] - v0[1], v2[2] - v0[2]};
        const Vec3f fn{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
        float dot = 0;
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k) dot += fn[k] * p.normals[p.indices[t + i]][k];
        EXPECT_GT(dot, 0.f) << "triangle " << t / 3;
      }
    }
  }
}

TEST(AssetCatalog, OriginAtTheFootprintCentreOnTheFloor) {
  for (const Asset& a : catalog().assets) {
    SCOPED_TRACE(a.name);
    EXPECT_NEAR(a.local_aabb.min[0] + a.local_aabb.max[0], 0.f, 2e-4f);
    EXPECT_NEAR(a.local_aabb.min[1] + a.local_aabb.max[1], 0.f, 2e-4f);
    if (a.name == "floor") {
      EXPECT_FLOAT_EQ(a.local_aabb.max[2], 0.f);  // the walking surface
    } else {
      EXPECT_FLOAT_EQ(a.local_aabb.min[2], 0.f);
    }
  }
}

TEST(AssetCatalog, SizesInTheStatedRanges) {
  struct Range {
    Vec3f lo, hi;
  };
  // Metres, x (width) y (depth) z (height), +-~15 % around the stated sizes.
  const std::map<std::string, Range> want = {
      {"shelf", {{0.76f, 0.33f, 1.14f}, {0.84f, 0.37f, 1.26f}}},
      {"cabinet", {{0.76f, 0.42f, 0.76f}, {0.84f, 0.48f, 0.84f}}},
      {"table", {{0.95f, 0.57f, 0.68f}, {1.05f, 0.63f, 0.76f}}},
      {"counter", {{1.52f, 0.57f, 0.86f}, {1.68f, 0.63f, 0.94f}}},
      {"bed", {{1.33f, 1.90f, 0.90f}, {1.47f, 2.10f, 1.00f}}},
      {"sofa", {{1.71f, 0.80f, 0.81f}, {1.89f, 0.88f, 0.89f}}},
      {"nightstand", {{0.47f, 0.38f, 0.52f}, {0.53f, 0.42f, 0.58f}}},
      {"bowl", {{0.14f, 0.14f, 0.05f}, {0.18f, 0.18f, 0.09f}}},
      {"cup", {{0.07f, 0.06f, 0.09f}, {0.10f, 0.09f, 0.11f}}},
      {"apple", {{0.07f, 0.07f, 0.07f}, {0.09f, 0.09f, 0.09f}}},
      {"box", {{0.13f, 0.13f, 0.13f}, {0.17f, 0.17f, 0.17f}}},
      {"book", {{0.14f, 0.21f, 0.025f}, {0.18f, 0.25f, 0.035f}}},
      {"shoe", {{0.09f, 0.25f, 0.09f}, {0.11f, 0.31f, 0.12f}}},
      {"bottle", {{0.06f, 0.06f, 0.23f}, {0.08f, 0.08f, 0.27f}}},
      // Unit panels, scaled by the world.
      {"wall", {{1, 1, 1}, {1, 1, 1}}},
      {"floor", {{1, 1, 1}, {1, 1, 1}}}};
  for (const Asset& a : catalog().assets) {
    SCOPED_TRACE(a.name);
    ASSERT_TRUE(want.count(a.name));
    const Range& r = want.at(a.name);
    const Vec3f e = extent(a.local_aabb);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(e[k], r.lo[k] - 1e-4f) << "axis " << k;
      EXPECT_LE(e[k], r.hi[k] + 1e-4f) << "axis " << k;
    }
  }
}

TEST(AssetCatalog, MassesAndCollisionShapes) {
  for (const Asset& a : catalog().assets) {
    SCOPED_TRACE(a.name);
    const Vec3f e = extent(a.local_aabb);
    const Vec3f c{0.5f * (a.local_aabb.min[0] + a.local_aabb.max[0]),
                  0.5f * (a.local_aabb.min[1] + a.local_aabb.max[1]),
                  0.5f * (a.local_aabb.min[2] + a.local_aabb.max[2])};
    if (a.kind != AssetKind::kObject) {
      EXPECT_EQ(a.mass, 0.f);
      ASSERT_EQ(a.collision.type, CollisionType::kBoxes);
      // The boxes cover the mesh: together they span its AABB.
      Box3 span = a.collision.boxes.front();
      for (const Box3& b : a.collision.boxes) {
        EXPECT_TRUE(within(b, a.local_aabb));
        for (int k = 0; k < 3; ++k) {
          span.min[k] = std::min(span.min[k], b.min[k]);
          span.max[k] = std::max(span.max[k], b.max[k]);
        }
      }
      EXPECT_TRUE(within(span, a.local_aabb) && within(a.local_aabb, span));
      continue;
    }
    EXPECT_GT(a.mass, 0.05f);
    EXPECT_LT(a.mass, 2.f);
    switch (a.collision.type) {
      case CollisionType::kHull: {
        ASSERT_GE(a.collision.hull_points.size(), 4u);
        const std::set<Vec3f> distinct(a.collision.hull_points.begin(),
                                       a.collision.hull_points.end());
        EXPECT_EQ(distinct.size(), a.collision.hull_points.size());
        for (const Vec3f& p : a.collision.hull_points) EXPECT_TRUE(within({p, p}, a.local_aabb));
        break;
      }
      case CollisionType::kBox:
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(a.collision.size[k], e[k], 2e-4f);
          EXPECT_NEAR(a.collision.centre[k], c[k], 2e-4f);
        }
        break;
      case CollisionType::kCylinder:
        EXPECT_NEAR(2 * a.collision.radius, std::max(e[0], e[1]), 2e-4f);
        EXPECT_NEAR(a.collision.height, e[2], 2e-4f);
        EXPECT_NEAR(a.collision.centre[2], c[2], 2e-4f);
        break;
      default:
        ADD_FAILURE() << "unexpected collision type " << collision_type_name(a.collision.type);
    }
  }
}

TEST(AssetCatalog, FurnitureCavitiesAreFreeSpaceInsideTheFurniture) {
  for (const Asset& a : catalog().assets) {
    if (a.kind != AssetKind::kFurniture) {
      EXPECT_TRUE(a.cavities.empty() && a.supports.empty()) << a.name;
      continue;
    }
    SCOPED_TRACE(a.name);
    // Every kind holds something in a cavity but the sofa, which stands on a
    // plinth: nothing fits inside or under it.
    EXPECT_EQ(a.cavities.empty(), a.name == "sofa");
    EXPECT_FALSE(a.supports.empty());
    std::set<std::string> names;
    for (const AssetRegion& r : a.cavities) {
      SCOPED_TRACE(r.name);
      EXPECT_TRUE(names.insert(r.name).second);
      EXPECT_TRUE(r.relation == EdgeType::kInside || r.relation == EdgeType::kUnder);
      EXPECT_TRUE(within(r.box, a.local_aabb));
      const Vec3f e = extent(r.box);
      EXPECT_GT(std::min({e[0], e[1], e[2]}), 0.1f);  // room for an object
      for (const Box3& b : a.collision.boxes) EXPECT_FALSE(intersects(r.box, b));
    }
  }
}

TEST(AssetCatalog, SupportsLieOnTopOfACollisionBox) {
  for (const Asset& a : catalog().assets) {
    if (a.kind != AssetKind::kFurniture) continue;
    SCOPED_TRACE(a.name);
    int on_top = 0;
    for (const AssetRegion& s : a.supports) {
      SCOPED_TRACE(s.name);
      EXPECT_EQ(s.box.min[2], s.box.max[2]);
      EXPECT_TRUE(within(s.box, a.local_aabb));
      on_top += s.relation == EdgeType::kOnTop;
      // Some board's top face at that height carries the whole surface.
      bool carried = false;
      for (const Box3& b : a.collision.boxes)
        carried = carried || (std::fabs(b.max[2] - s.box.min[2]) < 1e-5f &&
                              within({{s.box.min[0], s.box.min[1], b.min[2]}, s.box.max}, b));
      EXPECT_TRUE(carried);
      // Nothing of the furniture stands over its top surface (a headboard or
      // a sofa's back may rise beside it).
      if (s.relation == EdgeType::kOnTop)
        for (const Box3& b : a.collision.boxes) {
          const bool over = b.min[0] < s.box.max[0] - 1e-5f && s.box.min[0] < b.max[0] - 1e-5f &&
                            b.min[1] < s.box.max[1] - 1e-5f && s.box.min[1] < b.max[1] - 1e-5f;
          EXPECT_FALSE(over && b.max[2] > s.box.max[2] + 1e-5f);
        }
    }
    EXPECT_EQ(on_top, 1);
  }
}

TEST(AssetCatalog, MainColoursTellCategoriesApart) {
  // The colour covering the most surface, per asset, must differ between assets.
  std::vector<std::pair<std::string, std::array<float, 3>>> main;
  for (const Asset& a : catalog().assets) {
    double best = -1;
    std::array<float, 3> colour{};
    for (const MeshPart& p : a.mesh.parts) {
      double area = 0;
      for (size_t t = 0; t < p.indices.size(); t += 3) {
        const Vec3f& v0 = p.positions[p.indices[t]];
        const Vec3f& v1 = p.positions[p.indices[t + 1]];
        const Vec3f& v2 = p.positions[p.indices[t + 2]];
        const double e1[3] = {v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2]};
        const double e2[3] = {v2[0] - v0[0], v2[1] - v0[1], v2[2] - v0[2]};
        const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                     cz = e1[0] * e2[1] - e1[1] * e2[0];
        area += 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
      }
      if (area > best) best = area, colour = p.colour;
    }
    main.emplace_back(a.name, colour);
  }
  for (size_t i = 0; i < main.size(); ++i)
    for (size_t j = i + 1; j < main.size(); ++j) {
      float d2 = 0;
      for (int k = 0; k < 3; ++k)
        d2 += (main[i].second[k] - main[j].second[k]) * (main[i].second[k] - main[j].second[k]);
      EXPECT_GT(std::sqrt(d2), 0.15f) << main[i].first << " vs " << main[j].first;
    }
}

TEST(AssetCatalog, AssetsDirDefaultsToTheSourceTreeAndHonoursTheEnvironment) {
  const char* old = std::getenv("RELNAV_ASSETS");
  const std::string saved = old ? old : "";
  ::unsetenv("RELNAV_ASSETS");
  EXPECT_EQ(fs::weakly_canonical(assets_dir()), fs::weakly_canonical(kAssets));
  EXPECT_TRUE(fs::exists(default_catalog_path()));
  ::setenv("RELNAV_ASSETS", "/somewhere/else", 1);
  EXPECT_EQ(assets_dir(), fs::path("/somewhere/else"));
  ::setenv("RELNAV_ASSETS", "", 1);  // empty: as if unset
  EXPECT_EQ(fs::weakly_canonical(assets_dir()), fs::weakly_canonical(kAssets));
  if (old)
    ::setenv("RELNAV_ASSETS", saved.c_str(), 1);
  else
    ::unsetenv("RELNAV_ASSETS");
}

// ------------------------------------------------------------------ errors

// A small valid catalog (one furniture, one object, both on a cube mesh
// without normals) that each test breaks in one place.
class AssetCatalogErrors : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    write_file_atomic(dir_ / "cube.mtl", std::string("newmtl red\nKd 0.9 0.1 0.1\n"));
    write_file_atomic(dir_ / "cube.obj", std::string(kCube));
    base_ = json::parse(R"({"format": "relnav-assets-1", "assets": [
      {"name": "crate", "kind": "furniture", "mesh": "cube.obj", "mass": 0,
       "collision": {"type": "boxes", "boxes": [{"min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 1]}]},
       "cavities": [{"name": "in", "relation": "inside", "min": [-0.4, -0.4, 0.1], "max": [0.4, 0.4, 0.9]}],
       "supports": [{"name": "top", "relation": "on_top", "min": [-0.5, -0.5, 1], "max": [0.5, 0.5, 1]}]},
      {"name": "cube", "kind": "object", "mesh": "cube.obj", "mass": 0.5,
       "collision": {"type": "sphere", "radius": 0.5, "centre": [0, 0, 0.5]}}]})");
  }
  fs::path write(const json& j) {
    write_file_atomic(dir_ / "catalog.json", j.dump(2));
    return dir_ / "catalog.json";
  }
  // Loading `j` must fail with one line naming `file` and containing `part`.
  void expect_error(const json& j, const std::string& file, const std::string& part) {
    expect_error_at(write(j), file, part);
  }
  void expect_error_at(const fs::path& catalog_file, const std::string& file,
                       const std::string& part) {
    try {
      load_asset_catalog(catalog_file);
      ADD_FAILURE() << "no error; wanted one containing " << part;
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find((dir_ / file).string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
  static constexpr const char* kCube =
      "mtllib cube.mtl\n"
      "v -0.5 -0.5 0\nv 0.5 -0.5 0\nv -0.5 0.5 0\nv 0.5 0.5 0\n"
      "v -0.5 -0.5 1\nv 0.5 -0.5 1\nv -0.5 0.5 1\nv 0.5 0.5 1\n"
      "usemtl red\n"
      "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  json base_;
};

TEST_F(AssetCatalogErrors, ValidFixtureLoads) {
  const AssetCatalog cat = load_asset_catalog(write(base_));
  ASSERT_EQ(cat.assets.size(), 2u);
  const Asset& cube = cat.at("cube");
  EXPECT_EQ(cube.collision.type, CollisionType::kSphere);
  EXPECT_FLOAT_EQ(cube.collision.radius, 0.5f);
  ASSERT_EQ(cube.mesh.parts.size(), 1u);
  EXPECT_EQ(cube.mesh.parts[0].material, "red");
  EXPECT_FLOAT_EQ(cube.mesh.parts[0].colour[0], 0.9f);
  EXPECT_EQ(cube.mesh.triangle_count(), 12u);
  // Flat normals generated where the file has none.
  ASSERT_EQ(cube.mesh.parts[0].normals.size(), cube.mesh.parts[0].positions.size());
  for (const Vec3f& n : cube.mesh.parts[0].normals)
    EXPECT_NEAR(std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]), 1.f, 1e-5f);
  EXPECT_EQ(cat.at("crate").supports[0].relation, EdgeType::kOnTop);
}

TEST_F(AssetCatalogErrors, MissingCatalog) {
  expect_error_at(dir_ / "nope.json", "nope.json", "cannot open");
}

TEST_F(AssetCatalogErrors, MalformedJson) {
  write_file_atomic(dir_ / "catalog.json", std::string("{\"assets\": [\n{\"name\": "));
  expect_error_at(dir_ / "catalog.json", "catalog.json", "not valid JSON");
}

TEST_F(AssetCatalogErrors, BadFieldsAreNamed) {
  struct Case {
    std::string field;  // expected in the message
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"catalog.format", [](json& j) { j["format"] = "v0"; }},
      {"catalog.assets: missing", [](json& j) { j.erase("assets"); }},
      {"catalog.assets: expected at least one", [](json& j) { j["assets"] = json::array(); }},
      {"assets[1] (\"cube\").mass", [](json& j) { j["assets"][1]["mass"] = "heavy"; }},
      {"assets[1] (\"cube\").mass", [](json& j) { j["assets"][1]["mass"] = 0; }},
      {"assets[0] (\"crate\").mass", [](json& j) { j["assets"][0]["mass"] = 3; }},
      {"assets[1] (\"cube\").kind", [](json& j) { j["assets"][1]["kind"] = "animal"; }},
      {"assets[1].name", [](json& j) { j["assets"][1].erase("name"); }},
      {"assets[1] (\"crate\").name: duplicate", [](json& j) { j["assets"][1]["name"] = "crate"; }},
      {"assets[1] (\"cube\").mesh: missing", [](json& j) { j["assets"][1].erase("mesh"); }},
      {"assets[1] (\"cube\").colour: unknown field", [](json& j) { j["assets"][1]["colour"] = 1; }},
      {"assets[1] (\"cube\").cavities: unknown field",
       [](json& j) { j["assets"][1]["cavities"] = json::array(); }},
      {"assets[0] (\"crate\").collision.type",
       [](json& j) { j["assets"][0]["collision"]["type"] = "hull"; }},
      {"assets[1] (\"cube\").collision.type",
       [](json& j) {
         j["assets"][1]["collision"] = {{"type", "boxes"}};
       }},
      {"assets[1] (\"cube\").collision.radius",
       [](json& j) { j["assets"][1]["collision"]["radius"] = -1; }},
      {"assets[1] (\"cube\").collision.centre",
       [](json& j) {
         j["assets"][1]["collision"]["centre"] = {0, 0};
       }},
      {"assets[1] (\"cube\").collision.size",
       [](json& j) {
         j["assets"][1]["collision"] = {
             {"type", "box"}, {"size", {0.1, 0, 0.1}}, {"centre", {0, 0, 0}}};
       }},
      {"assets[0] (\"crate\").collision.boxes[0].min",
       [](json& j) {
         j["assets"][0]["collision"]["boxes"][0]["min"] = {0, "a", 0};
       }},
      {"assets[0] (\"crate\").collision.boxes[0]: min exceeds max",
       [](json& j) {
         j["assets"][0]["collision"]["boxes"][0]["min"] = {0, 0, 2};
       }},
      {"assets[0] (\"crate\").cavities: missing",
       [](json& j) { j["assets"][0].erase("cavities"); }},
      {"assets[0] (\"crate\").cavities[0].relation",
       [](json& j) { j["assets"][0]["cavities"][0]["relation"] = "on_top"; }},
      {"assets[0] (\"crate\").cavities[0]: min exceeds max",
       [](json& j) {
         j["assets"][0]["cavities"][0]["max"] = {0.4, -0.45, 0.9};
       }},
      {"assets[0] (\"crate\").supports[0]: a support surface must be flat",
       [](json& j) {
         j["assets"][0]["supports"][0]["max"] = {0.5, 0.5, 1.1};
       }},
      {"assets[0] (\"crate\").supports[0].relation",
       [](json& j) { j["assets"][0]["supports"][0]["relation"] = "nearby"; }},
      {"assets[0] (\"crate\").supports[0].name",
       [](json& j) { j["assets"][0]["supports"][0]["name"] = ""; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    json j = base_;
    c.edit(j);
    expect_error(j, "catalog.json", c.field);
  }
}

TEST_F(AssetCatalogErrors, MissingMeshNamesTheMeshAndTheEntry) {
  json j = base_;
  j["assets"][1]["mesh"] = "ghost.obj";
  expect_error(j, "ghost.obj", "cannot open mesh file");
  expect_error(j, "catalog.json", "assets[1] (\"cube\").mesh");
}

TEST_F(AssetCatalogErrors, MalformedMeshes) {
  json j = base_;
  j["assets"][1]["mesh"] = "bad.obj";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"garbage, not an OBJ file at all\n", "cannot load mesh"},
      {"", "cannot load mesh"},
      {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "cannot load mesh"},  // index out of range
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n", "mesh has no triangles"},
  };
  for (const auto& [text, part] : files) {
    SCOPED_TRACE(text);
    write_file_atomic(dir_ / "bad.obj", text);
    expect_error(j, "bad.obj", part);
  }
}

TEST_F(AssetCatalogErrors, MissingMaterialLibraryOrMaterial) {
  fs::remove(dir_ / "cube.mtl");
  expect_error(base_, "cube.obj", "cube.mtl");
  write_file_atomic(dir_ / "cube.mtl", std::string("newmtl blue\nKd 0 0 1\n"));
  expect_error(base_, "cube.obj", "usemtl red is not defined");
}

// ------------------------------------------------------------------ generator

class AssetGenerator : public TempDirTest {};

TEST_F(AssetGenerator, ReproducesTheCommittedAssets) {
  const std::string cmd = std::string("'") + RELNAV_MAKE_ASSETS_BIN + "' '" + dir_.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::set<std::string> generated;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    generated.insert(name);
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(kAssets / name)) << "not committed";
    EXPECT_TRUE(read_file(e.path()) == read_file(kAssets / name))
        << "assets/" << name
        << " differs from the generator's output; rerun relnav_make_assets assets";
  }
  EXPECT_GT(generated.size(), 24u);  // 12 OBJ + 12 MTL + catalog
  // Nothing stale: every committed data file comes from the generator.
  for (const auto& e : fs::directory_iterator(kAssets)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".obj" || ext == ".mtl" || ext == ".json") {
      EXPECT_TRUE(generated.count(e.path().filename().string())) << e.path();
    }
  }
}

}  // namespace
}  // namespace relnav
