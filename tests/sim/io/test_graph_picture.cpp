#include "sim/io/graph_picture.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace relnav {
namespace {

TEST(GraphPicture, RendersADecodablePng) {
  const Vocabulary vocab{{"room", "rectangle", "circle"}};
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  g.add_node(room);
  Node p;
  p.type = NodeType::kPlane;
  p.category = 1;
  g.add_node(p);
  Node c;
  c.category = 2;
  g.add_node(c);
  g.add_edge(0, 1, EdgeType::kContains);
  g.add_edge(0, 2, EdgeType::kContains);
  g.add_edge(2, 1, EdgeType::kAbove);
  const std::vector<uint8_t> png = render_graph_png(g, vocab);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  const cv::Mat img = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, 50);
  EXPECT_GT(img.rows, 50);
}

// A big graph drawn without its containment edges is many single nodes: they
// come as a block of rows, not as one row thousands of pixels wide.
TEST(GraphPicture, SingleNodesPackIntoABlock) {
  const Vocabulary vocab{{"room", "cabinet", "bottle"}};
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  g.add_node(room);
  for (int i = 0; i < 24; ++i) {
    Node n;
    n.type = i % 2 ? NodeType::kPlane : NodeType::kObject;
    n.category = 1 + i % 2;
    g.add_node(n);
    g.add_edge(0, i + 1, EdgeType::kContains);
  }
  g.add_edge(2, 1, EdgeType::kOnTop);
  GraphPictureOptions opt;
  opt.show_contains = false;
  const cv::Mat block = cv::imdecode(render_graph_png(g, vocab, opt), cv::IMREAD_COLOR);
  ASSERT_FALSE(block.empty());
  EXPECT_LT(block.cols, 4 * block.rows) << block.cols << " x " << block.rows;
  EXPECT_GT(block.cols, block.rows);
  opt.show_contains = true;  // one piece: the room over its contents
  const cv::Mat tree = cv::imdecode(render_graph_png(g, vocab, opt), cv::IMREAD_COLOR);
  ASSERT_FALSE(tree.empty());
  EXPECT_GT(tree.rows, 100);
}

TEST(GraphPicture, RejectsWrongNumberOfColours) {
  SceneGraph g;
  g.add_node(Node{});
  GraphPictureOptions opt;
  opt.node_fill = {{1, 2, 3}, {4, 5, 6}};
  EXPECT_THROW(render_graph_png(g, Vocabulary{{"room"}}, opt), std::invalid_argument);
}

TEST(GraphPicture, AttentionColourRunsBlueToRed) {
  const auto lo = attention_colour(0.f), mid = attention_colour(0.5f), hi = attention_colour(1.f);
  EXPECT_GT(lo[2], lo[0]);
  EXPECT_GT(hi[0], hi[2]);
  EXPECT_EQ(mid, (std::array<uint8_t, 3>{255, 255, 255}));
}

}  // namespace
}  // namespace relnav
