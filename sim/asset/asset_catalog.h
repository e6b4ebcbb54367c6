// The 3D world's authored assets (assets/catalog.json and its OBJ/MTL meshes),
// loaded into plain structs: render mesh, collision description, mass, and the
// furniture's cavities and support surfaces a scene generator places into.
// Asset coordinates: metres, +z up, +x right, -y front, origin at the centre
// of the footprint on the floor (see assets/make_assets.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "graph/scene_graph.h"
#include "sim/asset/mesh.h"

namespace relnav {

enum class AssetKind : int { kFurniture = 0, kObject = 1, kStructure = 2 };
const char* asset_kind_name(AssetKind k);

enum class CollisionType : int {
  kBoxes = 0,     // compound of axis-aligned boxes (furniture, structures)
  kHull = 1,      // convex hull of hull_points (the mesh's distinct vertices)
  kBox = 2,       // box of `size` about `centre`
  kCylinder = 3,  // `radius`, `height`, axis +z, about `centre`
  kSphere = 4,    // `radius` about `centre`
};
const char* collision_type_name(CollisionType t);

struct Collision {
  CollisionType type = CollisionType::kBoxes;
  std::vector<Box3> boxes;         // kBoxes
  std::vector<Vec3f> hull_points;  // kHull, sorted, no duplicates
  Vec3f centre{};                  // primitives
  Vec3f size{};                    // kBox, full extents
  float radius = 0.f;              // kCylinder, kSphere
  float height = 0.f;              // kCylinder
};

// A named box of a furniture asset. Cavities: free volume whose `relation` is
// kInside (between boards) or kUnder (below a table top). Supports: flat boxes
// (min z == max z) of surfaces objects can rest on, kOnTop for the top
// surface, kInside for boards within a cavity.
struct AssetRegion {
  std::string name;
  EdgeType relation = EdgeType::kInside;
  Box3 box;
};

struct Asset {
  std::string name;
  AssetKind kind = AssetKind::kObject;
  std::filesystem::path mesh_file;  // absolute, or as the catalog's folder was given
  Mesh mesh;
  Collision collision;
  float mass = 0.f;  // kg; 0 = static (furniture, structures)
  std::vector<AssetRegion> cavities;
  std::vector<AssetRegion> supports;
  Box3 local_aabb;  // of the mesh vertices
};

struct AssetCatalog {
  std::filesystem::path file;                        // the catalog.json it came from
  std::vector<Asset> assets;                         // in catalog order
  const Asset* find(const std::string& name) const;  // nullptr when absent
  const Asset& at(const std::string& name) const;    // throws std::out_of_range
};

// Parses the catalog and loads every mesh (paths relative to the catalog's
// folder). Throws std::runtime_error with a one-line message naming the file
// and, for a bad entry, the field (e.g. `assets[2] ("table").cavities[0].min`).
AssetCatalog load_asset_catalog(const std::filesystem::path& catalog_json);

// One OBJ (with its MTL) through assimp: triangulated, one MeshPart per
// material with its diffuse colour, unit normals (the file's, or flat ones
// where it has none), and Mesh::closed from is_closed_solid. Throws
// std::runtime_error naming the file.
Mesh load_mesh(const std::filesystem::path& file, const std::string& name);

// The assets folder: $RELNAV_ASSETS when set and non-empty, else the source
// tree's assets/ (compiled in as RELNAV_ASSETS_DIR).
std::filesystem::path assets_dir();
inline std::filesystem::path default_catalog_path() { return assets_dir() / "catalog.json"; }

}  // namespace relnav
