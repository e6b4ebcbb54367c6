#include "sim/asset/asset_catalog.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/base/json_strict.h"

#ifndef RELNAV_ASSETS_DIR
#define RELNAV_ASSETS_DIR "assets"
#endif

namespace relnav {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Messages must stay on one line (they end up in CLI errors and logs).
[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  std::string msg = file.string() + ": " + what;
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  std::replace(msg.begin(), msg.end(), '\r', ' ');
  throw std::runtime_error(msg);
}

bool read_text(const fs::path& file, std::string* out) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;
  std::ifstream f(file, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();  // sets failbit on an empty file, which is still readable
  *out = ss.str();
  return true;
}

// The catalog: a regular file of at most kMaxJsonFileBytes.
bool read_text_capped(const fs::path& file, std::string* out) {
  std::error_code ec;
  if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) > kMaxJsonFileBytes)
    fail(file, "asset catalog over " + std::to_string(kMaxJsonFileBytes) + " bytes");
  return read_text(file, out);
}

// Assimp silently invents a grey material when the MTL file is missing or a
// `usemtl` names nothing it defines, so check OBJ material references here.
void check_obj_materials(const fs::path& file, const std::string& text) {
  std::set<std::string> defined;
  std::vector<std::string> used;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream ls(line);
    std::string key, arg;
    ls >> key;
    if (key == "mtllib") {
      std::getline(ls >> std::ws, arg);
      while (!arg.empty() && std::isspace(static_cast<unsigned char>(arg.back()))) arg.pop_back();
      const fs::path mtl = file.parent_path() / arg;
      std::string mtl_text;
      if (!read_text(mtl, &mtl_text))
        fail(file, "cannot open its material library " + mtl.string());
      std::istringstream ml(mtl_text);
      std::string mline;
      while (std::getline(ml, mline)) {
        std::istringstream ms(mline);
        std::string mkey, name;
        if ((ms >> mkey >> name) && mkey == "newmtl") defined.insert(name);
      }
    } else if (key == "usemtl" && (ls >> arg)) {
      used.push_back(arg);
    }
  }
  for (const auto& name : used)
    if (!defined.count(name)) fail(file, "usemtl " + name + " is not defined by any mtllib");
}

std::string entry_ctx(size_t i, const json& e) {
  std::string ctx = "assets[" + std::to_string(i) + "]";
  if (e.is_object() && e.contains("name") && e["name"].is_string())
    ctx += " (\"" + e["name"].get<std::string>() + "\")";
  return ctx;
}

// Field readers: `ctx` is the path to the enclosing value, used in errors.
struct Reader {
  fs::path file;

  const json& field(const json& obj, const char* key, const std::string& ctx) const {
    if (!obj.is_object()) fail(file, ctx + ": expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(file, ctx + "." + key + ": missing");
    return *it;
  }
  void only_keys(const json& obj, std::initializer_list<const char*> keys,
                 const std::string& ctx) const {
    for (const auto& [k, v] : obj.items()) {
      (void)v;
      if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; }))
        fail(file, ctx + "." + k + ": unknown field");
    }
  }
  std::string string(const json& obj, const char* key, const std::string& ctx) const {
    const json& v = field(obj, key, ctx);
    if (!v.is_string() || v.get<std::string>().empty())
      fail(file, ctx + "." + key + ": expected a non-empty string");
    return v.get<std::string>();
  }
  float number(const json& obj, const char* key, const std::string& ctx, bool positive) const {
    const json& v = field(obj, key, ctx);
    const double d = v.is_number() ? v.get<double>() : NAN;
    if (!std::isfinite(d) || d < 0 || (positive && d == 0))
      fail(file, ctx + "." + key +
                     (positive ? ": expected a positive number" : ": expected a number >= 0"));
    return static_cast<float>(d);
  }
  Vec3f vec3(const json& obj, const char* key, const std::string& ctx) const {
    const json& v = field(obj, key, ctx);
    Vec3f out{};
    bool ok = v.is_array() && v.size() == 3;
    for (size_t k = 0; ok && k < 3; ++k) {
      ok = v[k].is_number() && std::isfinite(v[k].get<double>());
      if (ok) out[k] = v[k].get<float>();
    }
    if (!ok) fail(file, ctx + "." + key + ": expected an array of 3 finite numbers");
    return out;
  }
  Box3 box(const json& obj, const std::string& ctx) const {
    Box3 b{vec3(obj, "min", ctx), vec3(obj, "max", ctx)};
    for (int k = 0; k < 3; ++k)
      if (b.min[k] > b.max[k]) fail(file, ctx + ": min exceeds max");
    return b;
  }
  const json& array(const json& obj, const char* key, const std::string& ctx) const {
    const json& v = field(obj, key, ctx);
    if (!v.is_array()) fail(file, ctx + "." + key + ": expected an array");
    return v;
  }

  Collision collision(const json& c, AssetKind kind, const std::string& ctx) const {
    Collision out;
    const std::string type = string(c, "type", ctx);
    const bool is_object = kind == AssetKind::kObject;
    if (type == "boxes" && !is_object) {
      only_keys(c, {"type", "boxes"}, ctx);
      const json& boxes = array(c, "boxes", ctx);
      if (boxes.empty()) fail(file, ctx + ".boxes: expected at least one box");
      for (size_t i = 0; i < boxes.size(); ++i) {
        const std::string bctx = ctx + ".boxes[" + std::to_string(i) + "]";
        only_keys(boxes[i], {"min", "max"}, bctx);
        out.boxes.push_back(box(boxes[i], bctx));
      }
      out.type = CollisionType::kBoxes;
    } else if (type == "hull" && is_object) {
      only_keys(c, {"type"}, ctx);
      out.type = CollisionType::kHull;
    } else if (type == "box" && is_object) {
      only_keys(c, {"type", "size", "centre"}, ctx);
      out.type = CollisionType::kBox;
      out.size = vec3(c, "size", ctx);
      if (!(out.size[0] > 0 && out.size[1] > 0 && out.size[2] > 0))
        fail(file, ctx + ".size: expected positive extents");
      out.centre = vec3(c, "centre", ctx);
    } else if (type == "cylinder" && is_object) {
      only_keys(c, {"type", "radius", "height", "centre"}, ctx);
      out.type = CollisionType::kCylinder;
      out.radius = number(c, "radius", ctx, true);
      out.height = number(c, "height", ctx, true);
      out.centre = vec3(c, "centre", ctx);
    } else if (type == "sphere" && is_object) {
      only_keys(c, {"type", "radius", "centre"}, ctx);
      out.type = CollisionType::kSphere;
      out.radius = number(c, "radius", ctx, true);
      out.centre = vec3(c, "centre", ctx);
    } else {
      fail(file, ctx + ".type: \"" + type + "\" is not allowed for " + asset_kind_name(kind) +
                     (is_object ? " (hull, box, cylinder or sphere)" : " (boxes)"));
    }
    return out;
  }

  std::vector<AssetRegion> regions(const json& e, const char* key, bool supports,
                                   const std::string& ctx) const {
    std::vector<AssetRegion> out;
    const json& list = array(e, key, ctx);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string rctx = ctx + "." + key + "[" + std::to_string(i) + "]";
      only_keys(list[i], {"name", "relation", "min", "max"}, rctx);
      AssetRegion r;
      r.name = string(list[i], "name", rctx);
      const std::string rel = string(list[i], "relation", rctx);
      const bool ok =
          edge_type_from_name(rel, &r.relation) &&
          (supports ? (r.relation == EdgeType::kOnTop || r.relation == EdgeType::kInside)
                    : (r.relation == EdgeType::kInside || r.relation == EdgeType::kUnder));
      if (!ok)
        fail(file, rctx + ".relation: \"" + rel + "\" is not allowed" +
                       (supports ? " (on_top or inside)" : " (inside or under)"));
      r.box = box(list[i], rctx);
      if (supports && r.box.min[2] != r.box.max[2])
        fail(file, rctx + ": a support surface must be flat (min z == max z)");
      out.push_back(std::move(r));
    }
    return out;
  }
};

}  // namespace

const char* asset_kind_name(AssetKind k) {
  switch (k) {
    case AssetKind::kFurniture:
      return "furniture";
    case AssetKind::kObject:
      return "object";
    case AssetKind::kStructure:
      return "structure";
  }
  return "?";
}

const char* collision_type_name(CollisionType t) {
  switch (t) {
    case CollisionType::kBoxes:
      return "boxes";
    case CollisionType::kHull:
      return "hull";
    case CollisionType::kBox:
      return "box";
    case CollisionType::kCylinder:
      return "cylinder";
    case CollisionType::kSphere:
      return "sphere";
  }
  return "?";
}

const Asset* AssetCatalog::find(const std::string& name) const {
  for (const auto& a : assets)
    if (a.name == name) return &a;
  return nullptr;
}

const Asset& AssetCatalog::at(const std::string& name) const {
  if (const Asset* a = find(name)) return *a;
  throw std::out_of_range("asset catalog " + file.string() + " has no asset \"" + name + "\"");
}

Mesh load_mesh(const fs::path& file, const std::string& name) {
  std::string text;
  if (!read_text(file, &text)) fail(file, "cannot open mesh file");
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") check_obj_materials(file, text);

  // Normals: the file's own where present (our OBJs carry creased ones), flat
  // otherwise; smoothing here would round off every box edge.
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_GenNormals |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                         aiProcess_ValidateDataStructure);
  if (!scene) fail(file, std::string("cannot load mesh: ") + importer.GetErrorString());

  Mesh mesh;
  mesh.name = name;
  std::map<unsigned, size_t> part_of_material;  // assimp material -> mesh.parts index
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* am = scene->mMeshes[mi];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    if (!am->HasNormals()) fail(file, "mesh has no normals");
    auto [it, fresh] = part_of_material.emplace(am->mMaterialIndex, mesh.parts.size());
    if (fresh) {
      MeshPart part;
      const aiMaterial* mat = scene->mMaterials[am->mMaterialIndex];
      aiString mat_name;
      if (mat->Get(AI_MATKEY_NAME, mat_name) == AI_SUCCESS) part.material = mat_name.C_Str();
      aiColor3D c(0.8f, 0.8f, 0.8f);
      if (mat->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) part.colour = {c.r, c.g, c.b};
      mesh.parts.push_back(std::move(part));
    }
    MeshPart& part = mesh.parts[it->second];
    const uint32_t base = static_cast<uint32_t>(part.positions.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      aiVector3D n = am->mNormals[v];
      const float len = n.Length();
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail(file, "vertex " + std::to_string(v) + " is not finite");
      if (!(len > 1e-6f) || !std::isfinite(len))
        fail(file, "vertex " + std::to_string(v) + " has a degenerate normal");
      n /= len;
      part.positions.push_back({p.x, p.y, p.z});
      part.normals.push_back({n.x, n.y, n.z});
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // stray points or lines
      for (unsigned k = 0; k < 3; ++k) part.indices.push_back(base + face.mIndices[k]);
    }
  }
  if (mesh.triangle_count() == 0) fail(file, "mesh has no triangles");
  mesh.closed = is_closed_solid(mesh);
  return mesh;
}

AssetCatalog load_asset_catalog(const fs::path& catalog_json) {
  std::string text;
  if (!read_text_capped(catalog_json, &text)) fail(catalog_json, "cannot open asset catalog");
  json root;
  try {
    root = parse_json_strict(text);
  } catch (const std::invalid_argument& e) {
    fail(catalog_json, e.what());
  }
  const Reader rd{catalog_json};
  if (!root.is_object()) fail(catalog_json, "expected a JSON object");
  rd.only_keys(root, {"format", "conventions", "assets"}, "catalog");
  const std::string format = rd.string(root, "format", "catalog");
  if (format != "relnav-assets-1")
    fail(catalog_json, "catalog.format: \"" + format + "\" is not relnav-assets-1");
  const json& entries = rd.array(root, "assets", "catalog");
  if (entries.empty()) fail(catalog_json, "catalog.assets: expected at least one asset");

  AssetCatalog cat;
  cat.file = catalog_json;
  std::set<std::string> names;
  for (size_t i = 0; i < entries.size(); ++i) {
    const json& e = entries[i];
    const std::string ctx = entry_ctx(i, e);
    Asset a;
    a.name = rd.string(e, "name", ctx);
    if (!names.insert(a.name).second) fail(catalog_json, ctx + ".name: duplicate asset name");
    const std::string kind = rd.string(e, "kind", ctx);
    if (kind == "furniture") {
      a.kind = AssetKind::kFurniture;
      rd.only_keys(e, {"name", "kind", "mesh", "mass", "collision", "cavities", "supports"}, ctx);
    } else if (kind == "object" || kind == "structure") {
      a.kind = kind == "object" ? AssetKind::kObject : AssetKind::kStructure;
      rd.only_keys(e, {"name", "kind", "mesh", "mass", "collision"}, ctx);
    } else {
      fail(catalog_json, ctx + ".kind: \"" + kind + "\" is not furniture, object or structure");
    }
    // Furniture and structures are static; objects need a mass to fall.
    const bool dynamic = a.kind == AssetKind::kObject;
    a.mass = rd.number(e, "mass", ctx, dynamic);
    if (!dynamic && a.mass != 0.f)
      fail(catalog_json, ctx + ".mass: must be 0 (static) for " + kind);
    a.collision = rd.collision(rd.field(e, "collision", ctx), a.kind, ctx + ".collision");
    if (a.kind == AssetKind::kFurniture) {
      a.cavities = rd.regions(e, "cavities", false, ctx);
      a.supports = rd.regions(e, "supports", true, ctx);
    }
    a.mesh_file = catalog_json.parent_path() / rd.string(e, "mesh", ctx);
    try {
      a.mesh = load_mesh(a.mesh_file, a.name);
    } catch (const std::runtime_error& err) {
      throw std::runtime_error(std::string(err.what()) + " (" + catalog_json.string() + ": " + ctx +
                               ".mesh)");
    }
    a.local_aabb = bounds_of(a.mesh);
    if (a.collision.type == CollisionType::kHull) {
      for (const auto& p : a.mesh.parts)
        a.collision.hull_points.insert(a.collision.hull_points.end(), p.positions.begin(),
                                       p.positions.end());
      std::sort(a.collision.hull_points.begin(), a.collision.hull_points.end());
      a.collision.hull_points.erase(
          std::unique(a.collision.hull_points.begin(), a.collision.hull_points.end()),
          a.collision.hull_points.end());
    }
    cat.assets.push_back(std::move(a));
  }
  return cat;
}

fs::path assets_dir() {
  const char* env = std::getenv("RELNAV_ASSETS");
  if (env && *env) return fs::path(env);
  return fs::path(RELNAV_ASSETS_DIR);
}

}  // namespace relnav
