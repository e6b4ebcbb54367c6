// Scene-graph pictures laid out by Graphviz (dot), as in the report's figures.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "graph/scene_graph.h"

namespace relnav {

struct GraphPictureOptions {
  // One RGB fill per node (e.g. attention weights); empty = colour by node type.
  std::vector<std::array<uint8_t, 3>> node_fill;
  // Drop room->node containment edges, which dominate large graphs.
  bool show_contains = true;
  double dpi = 72;
};

// Encoded PNG bytes. Graphviz is not thread-safe; calls are serialised inside.
// Throws std::runtime_error when Graphviz fails.
std::vector<uint8_t> render_graph_png(const SceneGraph& g, const Vocabulary& vocab,
                                      const GraphPictureOptions& opt = {});

// Blue (0) to red (1) through white, for attention weights.
std::array<uint8_t, 3> attention_colour(float w);

}  // namespace relnav
