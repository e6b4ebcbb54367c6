#include "policy/graph_batch.h"

#include <gtest/gtest.h>

namespace relnav {
namespace {

GraphTensors chain(int n, int category) {
  SceneGraph g;
  for (int i = 0; i < n; ++i) {
    Node node;
    node.type = i == 0 ? NodeType::kRoom : NodeType::kObject;
    node.category = category;
    node.position = {static_cast<float>(i), 0, 0};
    g.add_node(node);
    if (i > 0) g.add_edge(0, i, EdgeType::kContains);
  }
  return to_tensors(g);
}

TEST(GraphBatch, ConcatenatesWithOffsetsAndBatchVector) {
  const GraphTensors a = chain(3, 1), b = chain(2, 2);
  const GraphBatch batch = collate_graphs({&a, &b});
  EXPECT_EQ(batch.num_graphs, 2);
  ASSERT_EQ(batch.node_type.size(0), 5);
  EXPECT_TRUE(torch::equal(batch.batch, torch::tensor({0, 0, 0, 1, 1}, torch::kInt64)));
  EXPECT_TRUE(torch::equal(batch.edge_index,
                           torch::tensor({0, 0, 3, 1, 2, 4}, torch::kInt64).view({2, 3})));
  EXPECT_TRUE(torch::equal(batch.category, torch::tensor({1, 1, 1, 2, 2}, torch::kInt64)));
  EXPECT_FLOAT_EQ(batch.features[4][0].item<float>(), 1.f);
  EXPECT_EQ(batch.features.size(1), kNodeFeatureDim);
}

}  // namespace
}  // namespace relnav
