// The 3D tasks' node categories: the catalog's furniture and object assets,
// and the types of rooms.
#pragma once

#include "graph/scene_graph.h"

namespace relnav {

// Node categories of the directed 3D task: index = category id. Structures
// (walls, floor) are part of the room and carry its category id (0).
const Vocabulary& vocabulary_3d();

// Every 3D category: vocabulary_3d() first, with the same ids, then the homes'
// furniture and the room types (the exploratory task's rooms are typed). Body
// category ids (World3D) index this list, so a directed scene's ids are those
// of vocabulary_3d().
const Vocabulary& vocabulary_home();

// vocabulary_home() and then "doorway", the category of doorway nodes
// (Env3DConfig::doorway_nodes); without them the homes' vocabulary, and so
// their models, stay what they were.
const Vocabulary& vocabulary_home_doorways();

}  // namespace relnav
