// The one geometric rule that turns 2D shapes into scene-graph relations.
#pragma once

#include "graph/geometry.h"
#include "graph/scene_graph.h"

namespace relnav {

enum class Relation2D { kNone, kAbove, kBelow };

// `object` relates to `plane` only when their horizontal extents overlap by more
// than zero pixels. Then it is above when its centre lies strictly above the
// plane's top edge, below when its centre lies strictly below the plane's bottom
// edge, and unrelated otherwise (beside or straddling the plane). The same rule
// applies to the task's circles and to every distractor.
Relation2D relation_2d(const Box2& object, const Box2& plane);

}  // namespace relnav
