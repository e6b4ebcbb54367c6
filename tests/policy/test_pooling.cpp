#include <gtest/gtest.h>

#include <random>

#include "policy/pooling.h"
#include "tests/policy/policy_test_util.h"

namespace relnav {
namespace {

using testing_util::batch_of;
using testing_util::hgt_graph;
using testing_util::random_scene_graph;

torch::Tensor i64(std::vector<int64_t> v) { return torch::tensor(v, torch::kInt64); }

TEST(Pooling, MeanPerGraphAndZeroForEmptyGraph) {
  const torch::Tensor x = torch::tensor({1.f, 2.f, 3.f, 4.f, 5.f, 6.f, -1.f, 1.f}).view({4, 2});
  const torch::Tensor batch = i64({0, 0, 2, 2});  // graph 1 is empty
  const torch::Tensor m = mean_pool(x, batch, 3);
  EXPECT_TRUE(torch::equal(m, torch::tensor({2.f, 3.f, 0.f, 0.f, 2.f, 3.5f}).view({3, 2})));
}

TEST(Pooling, TaskDrivenWeightsAreExactlyTheGoalMask) {
  // Graph 0: categories 0 1 2 3 2, goal target 2, reference 1.
  // Graph 1: categories 4 4 0, goal target 2, reference 3 -> no match.
  // Graph 2: categories 5 1, goal target 5, reference 5.
  const torch::Tensor category = i64({0, 1, 2, 3, 2, 4, 4, 0, 5, 1});
  const torch::Tensor batch = i64({0, 0, 0, 0, 0, 1, 1, 1, 2, 2});
  const torch::Tensor goal = i64({1, 2, 1, 1, 2, 3, 2, 5, 5}).view({3, 3});
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({10, 3});
  const PoolResult r = task_driven_pool(x, category, batch, 3, goal);
  EXPECT_TRUE(
      torch::equal(r.weights, torch::tensor({0.f, 1.f, 1.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})));
  ASSERT_TRUE(torch::isfinite(r.pooled).all().item<bool>());
  EXPECT_TRUE(torch::allclose(r.pooled[0], (x[1] + x[2] + x[4]) / 3));
  EXPECT_TRUE(torch::equal(r.pooled[1], torch::zeros({3})));  // no matching node: 0, not NaN
  EXPECT_TRUE(torch::allclose(r.pooled[2], x[8]));
  // The relation column plays no part in the mask.
  const torch::Tensor goal2 = goal.clone();
  goal2.select(1, 0).fill_(4);
  EXPECT_TRUE(torch::equal(task_driven_mask(category, batch, goal2), r.weights));
  // A fourth column, the goal's room, keeps that category's nodes too.
  const torch::Tensor with_room = torch::cat({goal, i64({0, 4, 1}).view({3, 1})}, 1);
  EXPECT_TRUE(torch::equal(task_driven_mask(category, batch, with_room),
                           torch::tensor({1.f, 1.f, 1.f, 0.f, 1.f, 1.f, 1.f, 0.f, 1.f, 1.f})));
  // also_keep (the doorways' category) is kept in every graph besides the goal's.
  EXPECT_TRUE(torch::equal(task_driven_mask(category, batch, goal, torch::kFloat32, 4),
                           torch::tensor({0.f, 1.f, 1.f, 0.f, 1.f, 1.f, 1.f, 0.f, 1.f, 0.f})));
  EXPECT_TRUE(torch::allclose(task_driven_pool(x, category, batch, 3, goal, 4).pooled[1], (x[5] + x[6]) / 2));
  EXPECT_THROW(task_driven_mask(category, batch, torch::zeros({3, 5}, torch::kInt64)), std::invalid_argument);
  // Gradients only reach masked nodes, and stay finite for the empty graph.
  torch::Tensor xg = x.clone().requires_grad_(true);
  task_driven_pool(xg, category, batch, 3, goal).pooled.sum().backward();
  ASSERT_TRUE(torch::isfinite(xg.grad()).all().item<bool>());
  EXPECT_TRUE(torch::equal(xg.grad().ne(0).any(1).to(torch::kFloat32), r.weights));
}

TEST(Pooling, TaskDrivenRejectsBadGoal) {
  const torch::Tensor x = torch::randn({2, 3});
  EXPECT_THROW(task_driven_pool(x, i64({0, 1}), i64({0, 0}), 1, i64({1, 2})),
               std::invalid_argument);
  EXPECT_THROW(task_driven_pool(x, i64({0, 1}), i64({0, 0}), 2, i64({1, 2, 3}).view({1, 3})),
               std::invalid_argument);
}

class LearnedPoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::manual_seed(8);
    std::mt19937 rng(8);
    graphs_ = {to_tensors(random_scene_graph(&rng, 2, 5, 9)),
               to_tensors(random_scene_graph(&rng, 1, 1, 9)),
               to_tensors(random_scene_graph(&rng, 2, 12, 9))};
    batch_ = batch_of(graphs_);
    const int64_t n = batch_.node_type.size(0);
    x0_ = torch::randn({n, 12});
    h_ = torch::randn({n, 10});
    goal_ = torch::randn({3, 6});
  }
  std::vector<GraphTensors> graphs_;
  GraphBatch batch_;
  torch::Tensor x0_, h_, goal_;
  LearnedAttentionPool pool_{12, 6, 16, /*num_layers=*/2};
};

TEST_F(LearnedPoolTest, WeightsAreASoftmaxPerGraph) {
  const PoolResult r = pool_(x0_, h_, hgt_graph(batch_), batch_.batch, 3, goal_);
  ASSERT_EQ(r.weights.sizes(), (std::vector<int64_t>{x0_.size(0)}));
  EXPECT_GT(r.weights.min().item<float>(), 0.f);
  const torch::Tensor sums = torch::zeros({3}).index_add(0, batch_.batch, r.weights);
  EXPECT_TRUE(torch::allclose(sums, torch::ones({3}), 1e-6, 1e-6));
  // Readout = weighted sum of the embeddings of each graph's nodes.
  const torch::Tensor expect =
      torch::zeros({3, 10}).index_add(0, batch_.batch, h_ * r.weights.unsqueeze(1));
  EXPECT_TRUE(torch::allclose(r.pooled, expect, 1e-6, 1e-6));
  // Not uniform: the scorer discriminates between nodes.
  const torch::Tensor w0 = r.weights.slice(0, 0, graphs_[0].num_nodes);
  EXPECT_GT((w0.max() - w0.min()).item<float>(), 1e-4);
}

TEST_F(LearnedPoolTest, WeightsDependOnTheGoal) {
  const HGTGraph g = hgt_graph(batch_);
  const torch::Tensor a = pool_(x0_, h_, g, batch_.batch, 3, goal_).weights;
  const torch::Tensor b = pool_(x0_, h_, g, batch_.batch, 3, goal_ + 1.f).weights;
  EXPECT_FALSE(torch::allclose(a, b, 1e-4, 1e-4));
}

TEST_F(LearnedPoolTest, ScorerIsTrainable) {
  const PoolResult r = pool_(x0_, h_, hgt_graph(batch_), batch_.batch, 3, goal_);
  r.pooled.pow(2).sum().backward();
  // The weights are a softmax of the scores per graph, which a shift of every
  // score leaves alone: the score layer's bias gets no gradient but rounding
  // noise, whose sign and size depend on summation order. Every other
  // parameter must learn.
  int with_grad = 0, others = 0;
  for (const auto& item : pool_->named_parameters()) {
    const torch::Tensor& p = item.value();
    ASSERT_TRUE(p.grad().defined()) << item.key();
    const float g = p.grad().abs().sum().item<float>();
    if (item.key() == "score.bias") {
      EXPECT_LT(g, 1e-5f);
      continue;
    }
    ++others;
    if (g > 0) ++with_grad;
    else ADD_FAILURE() << item.key() << " has no gradient";
  }
  EXPECT_EQ(with_grad, others);
  EXPECT_EQ(others + 1, static_cast<int>(pool_->parameters().size()));
}

}  // namespace
}  // namespace relnav
