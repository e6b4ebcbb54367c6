#include "sim/io/graph_json.h"

#include <stdexcept>

namespace relnav {

using nlohmann::json;

json graph_to_json(const SceneGraph& g, const Vocabulary& vocab) {
  json nodes = json::array();
  for (int i = 0; i < g.num_nodes(); ++i) {
    const Node& n = g.nodes[static_cast<size_t>(i)];
    json jn = {{"id", i},
               {"type", node_type_name(n.type)},
               {"type_id", static_cast<int>(n.type)},
               {"category", vocab.name(n.category)},
               {"category_id", n.category},
               {"position", n.position},
               {"size", n.size}};
    if (n.body_id >= 0) jn["body_id"] = n.body_id;
    nodes.push_back(std::move(jn));
  }
  json edges = json::array();
  for (const Edge& e : g.edges)
    edges.push_back({{"src", e.src},
                     {"dst", e.dst},
                     {"type", edge_type_name(e.type)},
                     {"type_id", static_cast<int>(e.type)}});
  return {{"nodes", std::move(nodes)}, {"edges", std::move(edges)}};
}

namespace {
[[noreturn]] void bad(const std::string& what) {
  throw std::runtime_error("graph.json: " + what);
}
}  // namespace

SceneGraph graph_from_json(const json& j, const Vocabulary& vocab) {
  if (!j.is_object() || !j.contains("nodes") || !j["nodes"].is_array())
    bad("missing array 'nodes'");
  if (!j.contains("edges") || !j["edges"].is_array()) bad("missing array 'edges'");
  SceneGraph g;
  try {
    for (const json& jn : j["nodes"]) {
      Node n;
      const int t = jn.at("type_id").get<int>();
      if (t < 0 || t >= kNumNodeTypes) bad("node type_id " + std::to_string(t) + " out of range");
      n.type = static_cast<NodeType>(t);
      n.category = jn.at("category_id").get<int>();
      if (n.category < 0 || n.category >= vocab.size())
        bad("node category_id " + std::to_string(n.category) + " out of range");
      n.position = jn.at("position").get<std::array<float, 3>>();
      n.size = jn.at("size").get<std::array<float, 3>>();
      n.body_id = jn.value("body_id", -1);
      g.add_node(n);
    }
    for (const json& je : j["edges"]) {
      const int s = je.at("src").get<int>(), d = je.at("dst").get<int>();
      const int t = je.at("type_id").get<int>();
      if (s < 0 || s >= g.num_nodes() || d < 0 || d >= g.num_nodes())
        bad("edge endpoint out of range");
      if (t < 0 || t >= kNumEdgeTypes) bad("edge type_id " + std::to_string(t) + " out of range");
      g.add_edge(s, d, static_cast<EdgeType>(t));
    }
  } catch (const json::exception& e) {
    bad(e.what());
  }
  return g;
}

}  // namespace relnav
