#include "graph/scene_graph.h"

#include <stdexcept>

namespace relnav {

namespace {
constexpr const char* kNodeTypeNames[kNumNodeTypes] = {"room", "plane", "object"};
constexpr const char* kEdgeTypeNames[kNumEdgeTypes] = {"contains", "above", "below",
                                                       "on_top",   "inside", "under"};
}  // namespace

const char* node_type_name(NodeType t) {
  const int i = static_cast<int>(t);
  return (i >= 0 && i < kNumNodeTypes) ? kNodeTypeNames[i] : "unknown";
}

const char* edge_type_name(EdgeType t) {
  const int i = static_cast<int>(t);
  return (i >= 0 && i < kNumEdgeTypes) ? kEdgeTypeNames[i] : "unknown";
}

bool edge_type_from_name(const std::string& name, EdgeType* out) {
  for (int i = 0; i < kNumEdgeTypes; ++i) {
    if (name == kEdgeTypeNames[i]) {
      *out = static_cast<EdgeType>(i);
      return true;
    }
  }
  return false;
}

int Vocabulary::id(const std::string& n) const {
  for (size_t i = 0; i < categories.size(); ++i)
    if (categories[i] == n) return static_cast<int>(i);
  return -1;
}

const std::string& Vocabulary::name(int i) const {
  if (i < 0 || i >= size())
    throw std::out_of_range("category id " + std::to_string(i) + " outside vocabulary of " +
                            std::to_string(size()));
  return categories[static_cast<size_t>(i)];
}

bool SceneGraph::operator==(const SceneGraph& o) const {
  if (nodes.size() != o.nodes.size() || edges.size() != o.edges.size()) return false;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node &a = nodes[i], &b = o.nodes[i];
    if (a.type != b.type || a.category != b.category || a.position != b.position ||
        a.size != b.size || a.body_id != b.body_id)
      return false;
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    const Edge &a = edges[i], &b = o.edges[i];
    if (a.src != b.src || a.dst != b.dst || a.type != b.type) return false;
  }
  return true;
}

void to_tensors(const SceneGraph& g, GraphTensors* out) {
  const size_t n = g.nodes.size(), e = g.edges.size();
  out->num_nodes = static_cast<int64_t>(n);
  out->num_edges = static_cast<int64_t>(e);
  out->node_type.resize(n);
  out->category.resize(n);
  out->features.resize(n * kNodeFeatureDim);
  for (size_t i = 0; i < n; ++i) {
    const Node& nd = g.nodes[i];
    out->node_type[i] = static_cast<int64_t>(nd.type);
    out->category[i] = nd.category;
    float* f = &out->features[i * kNodeFeatureDim];
    for (int k = 0; k < 3; ++k) {
      f[k] = nd.position[k];
      f[3 + k] = nd.size[k];
    }
  }
  out->edge_index.resize(2 * e);
  out->edge_type.resize(e);
  for (size_t j = 0; j < e; ++j) {
    out->edge_index[j] = g.edges[j].src;
    out->edge_index[e + j] = g.edges[j].dst;
    out->edge_type[j] = static_cast<int64_t>(g.edges[j].type);
  }
}

GraphTensors to_tensors(const SceneGraph& g) {
  GraphTensors t;
  to_tensors(g, &t);
  return t;
}

}  // namespace relnav
