#include "graph/scene_graph.h"

#include <gtest/gtest.h>

namespace relnav {
namespace {

SceneGraph three_nodes() {
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  g.add_node(room);
  Node plane;
  plane.type = NodeType::kPlane;
  plane.category = 1;
  plane.position = {0.25f, 0.5f, 0};
  plane.size = {0.2f, 0.1f, 0};
  g.add_node(plane);
  Node obj;
  obj.category = 2;
  obj.position = {0.3f, 0.2f, 0};
  obj.size = {0.1f, 0.1f, 0};
  g.add_node(obj);
  g.add_edge(0, 1, EdgeType::kContains);
  g.add_edge(0, 2, EdgeType::kContains);
  g.add_edge(2, 1, EdgeType::kAbove);
  return g;
}

TEST(SceneGraph, TensorsFollowGeometricLayout) {
  const GraphTensors t = to_tensors(three_nodes());
  ASSERT_EQ(t.num_nodes, 3);
  ASSERT_EQ(t.num_edges, 3);
  EXPECT_EQ(t.node_type, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(t.category, (std::vector<int64_t>{0, 1, 2}));
  ASSERT_EQ(t.features.size(), 3u * kNodeFeatureDim);
  EXPECT_FLOAT_EQ(t.features[1 * kNodeFeatureDim + 0], 0.25f);
  EXPECT_FLOAT_EQ(t.features[1 * kNodeFeatureDim + 3], 0.2f);
  EXPECT_FLOAT_EQ(t.features[2 * kNodeFeatureDim + 1], 0.2f);
  EXPECT_EQ(t.edge_index, (std::vector<int64_t>{0, 0, 2, 1, 2, 1}));
  EXPECT_EQ(t.edge_type, (std::vector<int64_t>{0, 0, 1}));
}

TEST(SceneGraph, EqualityNoticesEveryField) {
  const SceneGraph a = three_nodes();
  SceneGraph b = a;
  EXPECT_TRUE(a == b);
  b.nodes[2].position[0] += 1e-6f;
  EXPECT_FALSE(a == b);
  b = a;
  b.edges[2].type = EdgeType::kBelow;
  EXPECT_FALSE(a == b);
}

TEST(SceneGraph, EdgeTypeNamesRoundTrip) {
  for (int i = 0; i < kNumEdgeTypes; ++i) {
    EdgeType t;
    ASSERT_TRUE(edge_type_from_name(edge_type_name(static_cast<EdgeType>(i)), &t));
    EXPECT_EQ(static_cast<int>(t), i);
  }
  EdgeType t;
  EXPECT_FALSE(edge_type_from_name("beside", &t));
}

TEST(Vocabulary, LooksUpBothWays) {
  const Vocabulary v{{"room", "circle"}};
  EXPECT_EQ(v.id("circle"), 1);
  EXPECT_EQ(v.id("square"), -1);
  EXPECT_EQ(v.name(0), "room");
  EXPECT_THROW(v.name(2), std::out_of_range);
}

}  // namespace
}  // namespace relnav
