#include "graph/relations_2d.h"

#include <gtest/gtest.h>

namespace relnav {
namespace {

const Box2 kPlane{40, 50, 80, 60};  // x 40..80, y 50..60 (y down)

TEST(Relation2D, AboveWhenCentreAboveTopEdgeAndOverlapping) {
  EXPECT_EQ(relation_2d({50, 30, 60, 40}, kPlane), Relation2D::kAbove);
}

TEST(Relation2D, BelowWhenCentreBelowBottomEdgeAndOverlapping) {
  EXPECT_EQ(relation_2d({70, 65, 90, 75}, kPlane), Relation2D::kBelow);
}

TEST(Relation2D, NoneWithoutHorizontalOverlap) {
  EXPECT_EQ(relation_2d({10, 20, 39.9f, 30}, kPlane), Relation2D::kNone);
  EXPECT_EQ(relation_2d({80.1f, 20, 90, 30}, kPlane), Relation2D::kNone);
}

TEST(Relation2D, TouchingEdgesIsNotOverlap) {
  EXPECT_EQ(relation_2d({30, 20, 40, 30}, kPlane), Relation2D::kNone);
}

TEST(Relation2D, NoneWhenCentreWithinPlaneRows) {
  EXPECT_EQ(relation_2d({50, 45, 60, 65}, kPlane), Relation2D::kNone);  // straddles
  EXPECT_EQ(relation_2d({50, 40, 60, 60}, kPlane), Relation2D::kNone);  // centre on top edge
}

TEST(Relation2D, JustAboveAndJustBelowTheEdges) {
  EXPECT_EQ(relation_2d({50, 39.9f, 60, 59.9f}, kPlane), Relation2D::kAbove);
  EXPECT_EQ(relation_2d({50, 50.1f, 60, 70.1f}, kPlane), Relation2D::kBelow);
}

TEST(Relation2D, LargeObjectOverlappingHorizontally) {
  // A distractor wider than the plane still relates when its centre is clear.
  EXPECT_EQ(relation_2d({0, 0, 200, 20}, kPlane), Relation2D::kAbove);
}

}  // namespace
}  // namespace relnav
