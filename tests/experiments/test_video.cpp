// The video compositor's graph focus (experiments/video.h), in process.
#include <gtest/gtest.h>

#include "experiments/video.h"

namespace relnav::experiments {
namespace {

// A room (0), the goal's circle (1) and rectangle (2), and ten triangles.
SceneGraph scene_with_distractors() {
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  g.add_node(room);
  for (int category : {1, 2, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3}) {
    Node n;
    n.category = category;
    g.add_node(n);
  }
  g.add_edge(1, 2, EdgeType::kAbove);
  g.add_edge(5, 2, EdgeType::kBelow);
  g.add_edge(0, 7, EdgeType::kContains);
  return g;
}

TEST(FocusGraph, KeepsTheGoalTheRoomsAndTheMostAttendedAndCountsTheRest) {
  const SceneGraph g = scene_with_distractors();
  Goal goal;
  goal.target_category = 1;
  goal.reference_category = 2;
  std::vector<float> w(13, 0.f);
  w[1] = w[2] = 0.3f;
  w[5] = 0.2f;
  w[7] = 0.1f;
  w[9] = 0.05f;
  w[11] = 0.05f;
  const FocusedGraph f = focus_graph(g, goal, w, 6);
  ASSERT_EQ(f.graph.num_nodes(), 6);  // room, circle, rectangle, then nodes 5, 7 and one of 9 and 11
  EXPECT_EQ(f.graph.nodes[0].type, NodeType::kRoom);
  EXPECT_EQ(f.weights, (std::vector<float>{0.f, 0.3f, 0.3f, 0.2f, 0.1f, 0.05f}));
  EXPECT_EQ(f.left_out, 7);
  EXPECT_NEAR(f.left_out_weight, 0.05, 1e-6);
  ASSERT_EQ(f.graph.num_edges(), 3);  // every edge has both ends kept, renumbered
  EXPECT_EQ(f.graph.edges[1].src, 3);
  EXPECT_EQ(f.graph.edges[1].dst, 2);
  EXPECT_EQ(f.graph.edges[2].dst, 4);

  // Without weights: the goal and the room alone; a small graph stays whole.
  const FocusedGraph plain = focus_graph(g, goal, {}, 6);
  EXPECT_EQ(plain.graph.num_nodes(), 3);
  EXPECT_TRUE(plain.weights.empty());
  EXPECT_EQ(plain.left_out, 10);
  EXPECT_EQ(plain.left_out_weight, 0.f);
  const FocusedGraph whole = focus_graph(g, goal, w, 13);
  EXPECT_EQ(whole.graph, g);
  EXPECT_EQ(whole.left_out, 0);
  EXPECT_EQ(whole.weights, w);
}

}  // namespace
}  // namespace relnav::experiments
