// Variable-size scene graphs batched by concatenation with a batch vector, as
// PyTorch Geometric does: node indices of graph k are offset by the node counts
// of graphs 0..k-1. Nothing is padded.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "graph/scene_graph.h"

namespace relnav {

struct GraphBatch {
  torch::Tensor node_type;   // [N] int64
  torch::Tensor category;    // [N] int64
  torch::Tensor features;    // [N, kNodeFeatureDim] float32
  torch::Tensor edge_index;  // [2, E] int64
  torch::Tensor edge_type;   // [E] int64
  torch::Tensor batch;       // [N] int64, graph index of each node
  int64_t num_graphs = 0;
};

GraphBatch collate_graphs(const std::vector<const GraphTensors*>& graphs);

}  // namespace relnav
