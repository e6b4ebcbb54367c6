// Scene graph shared by every task: typed nodes, typed directed edges, and a
// flat "tensors-to-be" form that policy/ turns into LibTorch tensors.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace relnav {

enum class NodeType : int { kRoom = 0, kPlane = 1, kObject = 2 };
inline constexpr int kNumNodeTypes = 3;

// One vocabulary for relations, used by edges and by goals alike.
enum class EdgeType : int {
  kContains = 0,  // room -> node
  kAbove = 1,     // object -> plane (2D)
  kBelow = 2,     // object -> plane (2D)
  kOnTop = 3,     // object -> furniture (3D)
  kInside = 4,    // object -> furniture (3D)
  kUnder = 5,     // object -> furniture (3D)
};
inline constexpr int kNumEdgeTypes = 6;

const char* node_type_name(NodeType t);
const char* edge_type_name(EdgeType t);
// Returns false when `name` is not a known relation.
bool edge_type_from_name(const std::string& name, EdgeType* out);

// Category names of one task; ids index this list.
struct Vocabulary {
  std::vector<std::string> categories;
  int id(const std::string& name) const;  // -1 when absent
  const std::string& name(int id) const;  // throws std::out_of_range
  int size() const { return static_cast<int>(categories.size()); }
};

// position and size are task-normalised: 2D uses image fractions with z = 0;
// 3D uses metres relative to the agent.
struct Node {
  NodeType type = NodeType::kObject;
  int category = 0;
  std::array<float, 3> position{};
  std::array<float, 3> size{};
  int body_id = -1;  // simulator body (3D); -1 where there is none
};

struct Edge {
  int src = 0;
  int dst = 0;
  EdgeType type = EdgeType::kContains;
};

struct SceneGraph {
  std::vector<Node> nodes;
  std::vector<Edge> edges;

  int add_node(const Node& n) {
    nodes.push_back(n);
    return static_cast<int>(nodes.size()) - 1;
  }
  void add_edge(int src, int dst, EdgeType type) { edges.push_back({src, dst, type}); }
  // Keeps capacity so that per-step rebuilding does not allocate.
  void clear() {
    nodes.clear();
    edges.clear();
  }
  int num_nodes() const { return static_cast<int>(nodes.size()); }
  int num_edges() const { return static_cast<int>(edges.size()); }
  bool operator==(const SceneGraph& o) const;
};

// Node features: position (3) then size (3).
inline constexpr int kNodeFeatureDim = 6;

// Plain arrays in the layout PyTorch Geometric uses; no LibTorch here.
struct GraphTensors {
  int64_t num_nodes = 0;
  int64_t num_edges = 0;
  std::vector<int64_t> node_type;   // [N]
  std::vector<int64_t> category;    // [N]
  std::vector<float> features;      // [N, kNodeFeatureDim], row-major
  std::vector<int64_t> edge_index;  // [2, E], row 0 = src, row 1 = dst
  std::vector<int64_t> edge_type;   // [E]
};

GraphTensors to_tensors(const SceneGraph& g);
void to_tensors(const SceneGraph& g, GraphTensors* out);  // reuses out's storage

}  // namespace relnav
