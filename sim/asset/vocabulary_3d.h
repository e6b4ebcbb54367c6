// The 3D task's node categories: the catalog's furniture and object assets.
#pragma once

#include "graph/scene_graph.h"

namespace relnav {

// Node categories of the 3D task: index = category id. Structures (walls,
// floor) are part of the room and carry its category id (0).
const Vocabulary& vocabulary_3d();

}  // namespace relnav
