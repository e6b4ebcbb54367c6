// A home's floor plan as the start of a 3D world: the floor, the walls and a
// typed room node per room. The explore scene adds furniture and objects.
#pragma once

#include "sim/home/home_layout.h"
#include "sim/physics/world_spec.h"

namespace relnav {

// Bodies: "floor_0", "floor_1", ... (a slab per room, top at z = 0, reaching
// half way under its walls, so that neighbours' floors meet under doorways),
// then "wall_0", "wall_1", ... in layout order. Rooms: one per layout room, its
// interior from the floor to the wall height, its category the room type's
// id in vocabulary_home().
WorldSpec home_world_spec(const HomeLayout& home);

}  // namespace relnav
