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
