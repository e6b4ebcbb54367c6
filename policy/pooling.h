// Graph readouts over a GraphBatch's batch vector (graphs concatenated, no
// padding): mean, task-driven (TD) mask, and learned (LN) attention.
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "graph/scene_graph.h"
#include "policy/hgt.h"

namespace relnav {

struct PoolResult {
  torch::Tensor pooled;   // [num_graphs, D]
  torch::Tensor weights;  // [N] per-node weight used
};

// x: [N, D], batch: [N] int64 -> [num_graphs, D]; an empty graph gives zeros.
torch::Tensor mean_pool(const torch::Tensor& x, const torch::Tensor& batch, int64_t num_graphs);

// 1 for nodes whose category is the target or the reference category of their
// graph's goal, or its room's where the goal names one, or `also_keep` (the
// doorways) when that is >= 0, else 0. goal: [num_graphs, 3] int64
// (relation, target, reference), or [num_graphs, 4] with the room. Returned
// in `dtype`.
torch::Tensor task_driven_mask(const torch::Tensor& category, const torch::Tensor& batch,
                               const torch::Tensor& goal,
                               torch::ScalarType dtype = torch::kFloat32, int64_t also_keep = -1);

// Mean of the masked nodes of each graph; a graph with no matching node gives
// a zero vector. weights = the mask.
PoolResult task_driven_pool(const torch::Tensor& x, const torch::Tensor& category,
                            const torch::Tensor& batch, int64_t num_graphs,
                            const torch::Tensor& goal, int64_t also_keep = -1);

// Learned attention: a separate, small HGT scores each node from its input
// features and the goal embedding; weights are a softmax over the nodes of
// each graph, and the readout is the weighted sum of the main encoder's node
// embeddings.
class LearnedAttentionPoolImpl : public torch::nn::Module {
 public:
  LearnedAttentionPoolImpl(int64_t node_in_dim, int64_t goal_dim, int64_t hidden,
                           int64_t num_layers = 1, int64_t num_node_types = kNumNodeTypes,
                           int64_t num_edge_types = 2 * kNumEdgeTypes, int64_t heads = 2);
  // Per-node attention logits [N]. node_inputs: [N, node_in_dim],
  // goal_emb: [num_graphs, goal_dim].
  torch::Tensor scores(const torch::Tensor& node_inputs, const HGTGraph& g,
                       const torch::Tensor& batch, const torch::Tensor& goal_emb);
  // embeddings: [N, D] to pool.
  PoolResult forward(const torch::Tensor& node_inputs, const torch::Tensor& embeddings,
                     const HGTGraph& g, const torch::Tensor& batch, int64_t num_graphs,
                     const torch::Tensor& goal_emb);

 private:
  torch::nn::Linear input_{nullptr};
  HGTEncoder gnn_{nullptr};
  torch::nn::Linear score_{nullptr};
};
TORCH_MODULE(LearnedAttentionPool);

}  // namespace relnav
