#include "sim/io/graph_json.h"

#include <gtest/gtest.h>

namespace relnav {
namespace {

const Vocabulary kVocab{{"room", "rectangle", "circle"}};

SceneGraph sample() {
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  g.add_node(room);
  Node p;
  p.type = NodeType::kPlane;
  p.category = 1;
  p.position = {0.1f, 0.2f, 0.f};
  p.size = {0.3f, 0.05f, 0.f};
  p.body_id = 7;
  g.add_node(p);
  g.add_edge(0, 1, EdgeType::kContains);
  return g;
}

TEST(GraphJson, RoundTripsExactly) {
  const SceneGraph g = sample();
  const nlohmann::json j = graph_to_json(g, kVocab);
  EXPECT_EQ(j["nodes"][1]["category"], "rectangle");
  EXPECT_EQ(j["nodes"][1]["type"], "plane");
  EXPECT_EQ(j["edges"][0]["type"], "contains");
  EXPECT_FALSE(j["nodes"][0].contains("body_id"));
  EXPECT_EQ(j["nodes"][1]["body_id"], 7);
  const SceneGraph back = graph_from_json(nlohmann::json::parse(j.dump()), kVocab);
  EXPECT_TRUE(back == g);
}

TEST(GraphJson, RejectsMalformedInput) {
  EXPECT_THROW(graph_from_json(nlohmann::json::object(), kVocab), std::runtime_error);
  nlohmann::json j = graph_to_json(sample(), kVocab);
  j["edges"][0]["dst"] = 5;
  EXPECT_THROW(graph_from_json(j, kVocab), std::runtime_error);
  j = graph_to_json(sample(), kVocab);
  j["nodes"][1]["category_id"] = 9;
  EXPECT_THROW(graph_from_json(j, kVocab), std::runtime_error);
  j = graph_to_json(sample(), kVocab);
  j["nodes"][1].erase("position");
  EXPECT_THROW(graph_from_json(j, kVocab), std::runtime_error);
}

}  // namespace
}  // namespace relnav
