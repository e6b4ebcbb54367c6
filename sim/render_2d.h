#pragma once

#include "sim/image.h"
#include "sim/scene_2d.h"

namespace relnav {

// Draws the scene in its draw order (later shapes occlude earlier ones) with
// anti-aliased edges at 1/16-pixel precision. `out` is resized, storage reused.
void render_scene_2d(const Scene2D& scene, ImageU8* out);

}  // namespace relnav
