#include "policy/graph_batch.h"

#include <algorithm>

namespace relnav {

GraphBatch collate_graphs(const std::vector<const GraphTensors*>& graphs) {
  int64_t n = 0, e = 0;
  for (const GraphTensors* g : graphs) {
    n += g->num_nodes;
    e += g->num_edges;
  }
  const auto i64 = torch::TensorOptions().dtype(torch::kInt64);
  GraphBatch b;
  b.num_graphs = static_cast<int64_t>(graphs.size());
  b.node_type = torch::empty({n}, i64);
  b.category = torch::empty({n}, i64);
  b.features = torch::empty({n, kNodeFeatureDim}, torch::kFloat32);
  b.edge_index = torch::empty({2, e}, i64);
  b.edge_type = torch::empty({e}, i64);
  b.batch = torch::empty({n}, i64);
  int64_t* nt = b.node_type.data_ptr<int64_t>();
  int64_t* cat = b.category.data_ptr<int64_t>();
  float* feat = b.features.data_ptr<float>();
  int64_t* src = b.edge_index.data_ptr<int64_t>();
  int64_t* dst = src + e;
  int64_t* et = b.edge_type.data_ptr<int64_t>();
  int64_t* bv = b.batch.data_ptr<int64_t>();
  int64_t node_off = 0, edge_off = 0;
  for (size_t k = 0; k < graphs.size(); ++k) {
    const GraphTensors& g = *graphs[k];
    std::copy(g.node_type.begin(), g.node_type.end(), nt + node_off);
    std::copy(g.category.begin(), g.category.end(), cat + node_off);
    std::copy(g.features.begin(), g.features.end(), feat + node_off * kNodeFeatureDim);
    std::fill(bv + node_off, bv + node_off + g.num_nodes, static_cast<int64_t>(k));
    for (int64_t j = 0; j < g.num_edges; ++j) {
      src[edge_off + j] = g.edge_index[static_cast<size_t>(j)] + node_off;
      dst[edge_off + j] = g.edge_index[static_cast<size_t>(g.num_edges + j)] + node_off;
      et[edge_off + j] = g.edge_type[static_cast<size_t>(j)];
    }
    node_off += g.num_nodes;
    edge_off += g.num_edges;
  }
  return b;
}

}  // namespace relnav
