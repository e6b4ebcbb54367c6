// Heterogeneous Graph Transformer (Hu et al., WWW 2020) for the scene graph:
// node-type-specific K/Q/V/output maps, edge-type-specific attention and
// message matrices per head, a learned relation prior mu per
// (source type, edge type, target type) and head, softmax over each target's
// incoming edges of all types, and a gated skip connection.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "graph/scene_graph.h"

namespace relnav {

// Rows grouped by a small integer type (node type or edge type). Built once a
// forward and shared by every typed map, so each type's weights are applied as
// one matmul over a contiguous block instead of per row.
struct TypeGroups {
  torch::Tensor perm;           // [N] rows ordered by type
  torch::Tensor inv_perm;       // [N] where row i went in perm
  std::vector<int64_t> counts;  // [num_types] rows per type
  // Throws std::invalid_argument when a type is outside [0, num_types).
  static TypeGroups make(const torch::Tensor& type, int64_t num_types);
};

// Index work of one graph batch that every HGT layer reuses.
struct HGTGraph {
  int64_t num_nodes = 0;
  torch::Tensor node_type;    // [N] int64
  torch::Tensor src, dst;     // [E] int64
  torch::Tensor prior_index;  // [E] (src_type * Te + edge_type) * Tn + dst_type
  TypeGroups node_groups, edge_groups;
  static HGTGraph make(const torch::Tensor& node_type, const torch::Tensor& edge_index,
                       const torch::Tensor& edge_type, int64_t num_node_types,
                       int64_t num_edge_types);
};

struct EdgeSet {
  torch::Tensor edge_index;  // [2, E] int64
  torch::Tensor edge_type;   // [E] int64
};

// Appends the reverse of every edge, typed t + num_edge_types, so that messages
// also flow against the stored direction (rooms and planes then receive from
// their objects). Convs then take 2 * num_edge_types edge types.
EdgeSet add_reverse_edges(const torch::Tensor& edge_index, const torch::Tensor& edge_type,
                          int64_t num_edge_types);

// One linear map per type: weight [T, in, out], bias [T, out].
class TypedLinearImpl : public torch::nn::Module {
 public:
  TypedLinearImpl(int64_t in_dim, int64_t out_dim, int64_t num_types);
  torch::Tensor forward(const torch::Tensor& x, const TypeGroups& groups);
  torch::Tensor weight, bias;
};
TORCH_MODULE(TypedLinear);

class HGTConvImpl : public torch::nn::Module {
 public:
  // out_dim must be divisible by heads.
  HGTConvImpl(int64_t in_dim, int64_t out_dim, int64_t num_node_types, int64_t num_edge_types,
              int64_t heads);
  // x: [N, in_dim] -> [N, out_dim].
  torch::Tensor forward(const torch::Tensor& x, const HGTGraph& g);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& node_type,
                        const torch::Tensor& edge_index, const torch::Tensor& edge_type);

  int64_t in_dim() const { return in_dim_; }
  int64_t out_dim() const { return out_dim_; }
  int64_t num_node_types() const { return num_node_types_; }
  int64_t num_edge_types() const { return num_edge_types_; }
  int64_t heads() const { return heads_; }

  // Public so tests and optimisers can reach them by name as well.
  torch::Tensor w_att, w_msg;  // [Te, H, d_k, d_k]
  torch::Tensor prior;         // [Tn, Te, Tn, H], mu of the paper, init 1
  torch::Tensor skip;          // [Tn], gate logits

 private:
  int64_t in_dim_, out_dim_, num_node_types_, num_edge_types_, heads_, d_k_;
  TypedLinear kqv_{nullptr};             // K, Q and V of a type fused into one matmul
  TypedLinear out_{nullptr};             // A-Linear of the paper
  torch::nn::Linear res_proj_{nullptr};  // only when in_dim != out_dim
};
TORCH_MODULE(HGTConv);

// Stacked HGTConv layers with ReLU between them.
class HGTEncoderImpl : public torch::nn::Module {
 public:
  HGTEncoderImpl(int64_t in_dim, int64_t hidden, int64_t num_layers = 3,
                 int64_t num_node_types = kNumNodeTypes, int64_t num_edge_types = 2 * kNumEdgeTypes,
                 int64_t heads = 4);
  torch::Tensor forward(const torch::Tensor& x, const HGTGraph& g);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& node_type,
                        const torch::Tensor& edge_index, const torch::Tensor& edge_type);
  const std::vector<HGTConv>& layers() const { return layers_; }

 private:
  std::vector<HGTConv> layers_;
};
TORCH_MODULE(HGTEncoder);

// Node input features: category embedding + node type embedding + a linear
// map of the kNodeFeatureDim geometric features, summed (same as
// concatenating then projecting, at a third of the width).
class NodeEmbeddingImpl : public torch::nn::Module {
 public:
  NodeEmbeddingImpl(int64_t vocab_size, int64_t dim, int64_t num_node_types = kNumNodeTypes);
  // -> [N, dim]
  torch::Tensor forward(const torch::Tensor& category, const torch::Tensor& node_type,
                        const torch::Tensor& features);

 private:
  int64_t vocab_size_, num_node_types_;
  torch::nn::Embedding category_{nullptr}, type_{nullptr};
  torch::nn::Linear features_{nullptr};
};
TORCH_MODULE(NodeEmbedding);

}  // namespace relnav
