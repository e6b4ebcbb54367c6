#include "sim/io/graph_picture.h"

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <mutex>
#include <stdexcept>
#include <string>

namespace relnav {

namespace {

std::mutex& graphviz_mutex() {
  static std::mutex m;
  return m;
}

// One context for the process: Graphviz 2.43's text-layout cache outlives a
// freed context (a use-after-free under ASan), so it is never freed.
GVC_t* graphviz_context() {
  static GVC_t* gvc = gvContext();
  if (!gvc) throw std::runtime_error("graphviz: cannot create context");
  return gvc;
}

std::string hex(const std::array<uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

const std::array<uint8_t, 3> kTypeFill[kNumNodeTypes] = {
    {0xd9, 0xd9, 0xd9},  // room
    {0x8e, 0xb8, 0xe5},  // plane
    {0xf4, 0xb4, 0x7a},  // object
};

// cgraph takes char* for names and attributes.
void set(void* obj, const char* key, const std::string& value) {
  agsafeset(obj, const_cast<char*>(key), const_cast<char*>(value.c_str()), const_cast<char*>(""));
}

bool drawn(const Edge& e, const GraphPictureOptions& opt) { return e.type != EdgeType::kContains || opt.show_contains; }

// The pieces the drawing falls into: without its containment edges a big
// graph is mostly single nodes.
int drawn_components(const SceneGraph& g, const GraphPictureOptions& opt) {
  std::vector<int> root(g.nodes.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&root](int i) {
    while (root[static_cast<size_t>(i)] != i) i = root[static_cast<size_t>(i)];
    return i;
  };
  int components = static_cast<int>(g.nodes.size());
  for (const Edge& e : g.edges) {
    const int a = find(e.src), b = find(e.dst);
    if (drawn(e, opt) && a != b) root[static_cast<size_t>(a)] = b, --components;
  }
  return components;
}

}  // namespace

std::array<uint8_t, 3> attention_colour(float w) {
  w = std::clamp(w, 0.f, 1.f);
  auto lerp = [](float a, float b, float t) { return static_cast<uint8_t>(a + (b - a) * t + 0.5f); };
  if (w < 0.5f) {
    const float t = w / 0.5f;  // dark blue -> white
    return {lerp(20, 255, t), lerp(60, 255, t), lerp(180, 255, t)};
  }
  const float t = (w - 0.5f) / 0.5f;  // white -> dark red
  return {lerp(255, 180, t), lerp(255, 20, t), lerp(255, 30, t)};
}

std::vector<uint8_t> render_graph_png(const SceneGraph& g, const Vocabulary& vocab,
                                      const GraphPictureOptions& opt) {
  if (!opt.node_fill.empty() && opt.node_fill.size() != g.nodes.size())
    throw std::invalid_argument("render_graph_png: node_fill has " +
                                std::to_string(opt.node_fill.size()) + " colours for " +
                                std::to_string(g.nodes.size()) + " nodes");
  std::lock_guard<std::mutex> lock(graphviz_mutex());
  GVC_t* gvc = graphviz_context();
  Agraph_t* graph = agopen(const_cast<char*>("scene"), Agdirected, nullptr);
  set(graph, "rankdir", "TB");
  set(graph, "dpi", std::to_string(opt.dpi));
  set(graph, "bgcolor", "white");
  set(graph, "fontname", "Helvetica");
  // The pieces in rows about twice as long as the block is high, in node
  // order, rather than dot's one row of them.
  const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(2.0 * drawn_components(g, opt)))));
  set(graph, "pack", "true");
  set(graph, "packmode", "array_" + std::to_string(columns));

  std::vector<Agnode_t*> nodes(g.nodes.size());
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const Node& n = g.nodes[i];
    const std::string name = "n" + std::to_string(i);
    Agnode_t* an = agnode(graph, const_cast<char*>(name.c_str()), 1);
    // 3D nodes name their body (the ids of state.json and seg.png); others their index.
    set(an, "label", vocab.name(n.category) + "\n" +
                         (n.body_id >= 0 ? "id " + std::to_string(n.body_id) : "#" + std::to_string(i)));
    set(an, "style", "filled");
    set(an, "fontname", "Helvetica");
    set(an, "fontsize", "10");
    set(an, "shape", n.type == NodeType::kRoom    ? "box"
                     : n.type == NodeType::kPlane ? "rectangle"
                                                  : "ellipse");
    const auto fill = opt.node_fill.empty() ? kTypeFill[static_cast<int>(n.type)] : opt.node_fill[i];
    set(an, "fillcolor", hex(fill));
    nodes[i] = an;
  }
  // Stagger contained objects over several ranks (as Graphviz's unflatten does)
  // so that 75 distractors make a block rather than a 5,000-pixel-wide row.
  int num_objects = 0;
  for (const Node& n : g.nodes) num_objects += n.type == NodeType::kObject;
  const int ranks = std::max(1, (num_objects + 11) / 12);
  int object_index = 0;
  for (const Edge& e : g.edges) {
    if (!drawn(e, opt)) continue;
    Agedge_t* ae = agedge(graph, nodes[static_cast<size_t>(e.src)],
                          nodes[static_cast<size_t>(e.dst)], nullptr, 1);
    set(ae, "fontname", "Helvetica");
    set(ae, "fontsize", "9");
    if (e.type == EdgeType::kContains) {
      set(ae, "color", "#9a9a9a");
      if (g.nodes[static_cast<size_t>(e.dst)].type == NodeType::kObject)
        set(ae, "minlen", std::to_string(1 + object_index++ % ranks));
    } else {
      set(ae, "label", edge_type_name(e.type));
      set(ae, "color", e.type == EdgeType::kAbove || e.type == EdgeType::kOnTop ? "#c0392b"
                       : e.type == EdgeType::kBelow || e.type == EdgeType::kUnder
                           ? "#2c6fbb"
                           : "#27853b");
    }
  }

  std::vector<uint8_t> png;
  if (gvLayout(gvc, graph, "dot") != 0) {
    agclose(graph);
    throw std::runtime_error("graphviz: dot layout failed");
  }
  char* data = nullptr;
  unsigned int len = 0;
  const int rc = gvRenderData(gvc, graph, "png", &data, &len);
  if (rc == 0 && data) png.assign(data, data + len);
  if (data) gvFreeRenderData(data);
  gvFreeLayout(gvc, graph);
  agclose(graph);
  if (rc != 0 || png.empty()) throw std::runtime_error("graphviz: PNG rendering failed");
  return png;
}

}  // namespace relnav
