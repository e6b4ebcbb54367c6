#include "graph/relations_2d.h"

#include <algorithm>

namespace relnav {

Relation2D relation_2d(const Box2& object, const Box2& plane) {
  const float overlap = std::min(object.x1, plane.x1) - std::max(object.x0, plane.x0);
  if (!(overlap > 0.f)) return Relation2D::kNone;
  const float cy = object.cy();
  if (cy < plane.y0) return Relation2D::kAbove;
  if (cy > plane.y1) return Relation2D::kBelow;
  return Relation2D::kNone;
}

}  // namespace relnav
