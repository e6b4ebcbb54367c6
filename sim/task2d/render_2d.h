#pragma once

#include "sim/env/image.h"
#include "sim/task2d/raster_2d.h"
#include "sim/task2d/scene_2d.h"

namespace relnav {

// Draws the scene in its draw order (later shapes occlude earlier ones) with
// anti-aliased edges (sim/task2d/raster_2d.h). `out` is resized, its storage reused.
void render_scene_2d(const Scene2D& scene, ImageU8* out);
// The same with shape i drawn in colours[i] (null: category colours) over
// `background` (pictures of attention, say). Throws std::invalid_argument
// unless there is one colour per shape.
void render_scene_2d(const Scene2D& scene, const std::vector<std::array<uint8_t, 3>>* colours,
                     const std::array<uint8_t, 3>& background, ImageU8* out);
// Draws into pixels the caller owns, which must be the scene's size with 3
// channels (std::invalid_argument otherwise).
void render_scene_2d(const Scene2D& scene, ImageSpan<uint8_t> out);

// The same picture drawn with OpenCV's LINE_AA primitives: the reference the
// fast renderer is tested against, and a row in bench_env_2d.
void render_scene_2d_opencv(const Scene2D& scene, ImageU8* out);

// The convex pieces whose union is the shape; returns how many (at most 6).
int shape_parts(const Shape2D& s, ConvexPart out[6]);

}  // namespace relnav
