#include "policy/pooling.h"

#include <stdexcept>
#include <string>

#include "policy/scatter.h"

namespace relnav {

namespace {

void check_batch(const torch::Tensor& x, const torch::Tensor& batch, int64_t num_graphs,
                 const char* fn) {
  if (x.dim() != 2 || batch.dim() != 1 || batch.size(0) != x.size(0))
    throw std::invalid_argument(std::string(fn) + ": expected x [N, D] and batch [N]");
  if (num_graphs < 0) throw std::invalid_argument(std::string(fn) + ": negative num_graphs");
}

// num_graphs < 0 accepts any number of rows.
void check_goal(const torch::Tensor& goal, int64_t num_graphs, const char* fn) {
  if (!goal.defined() || goal.dim() != 2 || (goal.size(1) != 3 && goal.size(1) != 4) ||
      goal.scalar_type() != torch::kInt64 || (num_graphs >= 0 && goal.size(0) != num_graphs))
    throw std::invalid_argument(std::string(fn) + ": goal must be [" +
                                (num_graphs >= 0 ? std::to_string(num_graphs) : std::string("B")) +
                                ", 3 or 4] int64");
}

}  // namespace

torch::Tensor mean_pool(const torch::Tensor& x, const torch::Tensor& batch, int64_t num_graphs) {
  check_batch(x, batch, num_graphs, "mean_pool");
  return scatter_mean(x, batch, num_graphs);
}

torch::Tensor task_driven_mask(const torch::Tensor& category, const torch::Tensor& batch,
                               const torch::Tensor& goal, torch::ScalarType dtype, int64_t also_keep) {
  if (category.dim() != 1 || batch.dim() != 1 || category.size(0) != batch.size(0))
    throw std::invalid_argument("task_driven_mask: expected category [N] and batch [N]");
  check_goal(goal, -1, "task_driven_mask");
  const torch::Tensor node_goal = goal.index_select(0, batch);  // [N, 3 or 4]
  torch::Tensor hit = category.eq(node_goal.select(1, 1)) | category.eq(node_goal.select(1, 2));
  if (goal.size(1) == 4) hit = hit | category.eq(node_goal.select(1, 3));  // the goal's room
  if (also_keep >= 0) hit = hit | category.eq(also_keep);
  return hit.to(dtype);
}

PoolResult task_driven_pool(const torch::Tensor& x, const torch::Tensor& category,
                            const torch::Tensor& batch, int64_t num_graphs,
                            const torch::Tensor& goal, int64_t also_keep) {
  check_batch(x, batch, num_graphs, "task_driven_pool");
  check_goal(goal, num_graphs, "task_driven_pool");
  PoolResult r;
  r.weights = task_driven_mask(category, batch, goal, x.scalar_type(), also_keep);
  const torch::Tensor total = scatter_sum(r.weights, batch, num_graphs).clamp_min(1);
  // clamp: a graph with no matching node sums to zero and stays zero.
  r.pooled = scatter_sum(x * r.weights.unsqueeze(1), batch, num_graphs) / total.unsqueeze(1);
  return r;
}

LearnedAttentionPoolImpl::LearnedAttentionPoolImpl(int64_t node_in_dim, int64_t goal_dim,
                                                   int64_t hidden, int64_t num_layers,
                                                   int64_t num_node_types, int64_t num_edge_types,
                                                   int64_t heads) {
  // The goal joins every node before message passing, so the scorer can ask
  // "is this the circle that is above a rectangle" rather than only "is it a circle".
  input_ = register_module("input", torch::nn::Linear(node_in_dim + goal_dim, hidden));
  gnn_ = register_module(
      "gnn", HGTEncoder(hidden, hidden, num_layers, num_node_types, num_edge_types, heads));
  score_ = register_module("score", torch::nn::Linear(hidden, 1));
}

torch::Tensor LearnedAttentionPoolImpl::scores(const torch::Tensor& node_inputs, const HGTGraph& g,
                                               const torch::Tensor& batch,
                                               const torch::Tensor& goal_emb) {
  if (goal_emb.dim() != 2 || batch.dim() != 1 || batch.size(0) != node_inputs.size(0))
    throw std::invalid_argument("LearnedAttentionPool: expected goal_emb [B, G] and batch [N]");
  const torch::Tensor z =
      torch::relu(input_(torch::cat({node_inputs, goal_emb.index_select(0, batch)}, 1)));
  return score_(torch::relu(gnn_->forward(z, g))).squeeze(1);
}

PoolResult LearnedAttentionPoolImpl::forward(const torch::Tensor& node_inputs,
                                             const torch::Tensor& embeddings, const HGTGraph& g,
                                             const torch::Tensor& batch, int64_t num_graphs,
                                             const torch::Tensor& goal_emb) {
  check_batch(embeddings, batch, num_graphs, "LearnedAttentionPool");
  if (goal_emb.size(0) != num_graphs)
    throw std::invalid_argument("LearnedAttentionPool: goal_emb has " +
                                std::to_string(goal_emb.size(0)) + " rows for " +
                                std::to_string(num_graphs) + " graphs");
  PoolResult r;
  r.weights = scatter_softmax(scores(node_inputs, g, batch, goal_emb), batch, num_graphs);
  r.pooled = scatter_sum(embeddings * r.weights.unsqueeze(1), batch, num_graphs);
  return r;
}

}  // namespace relnav
