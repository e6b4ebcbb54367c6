// The bridge from a World3D to the GL renderer.
#pragma once

#include <memory>

#include "sim/physics/world_3d.h"
#include "sim/render/render_gl.h"

namespace relnav {

// Renders a World3D with GlRenderer, uploading each asset's mesh on first use.
// Segmentation ids are body ids. One thread, like GlRenderer.
class WorldRenderer {
 public:
  WorldRenderer(int width, int height);
  ~WorldRenderer();
  WorldRenderer(WorldRenderer&&) noexcept;
  WorldRenderer& operator=(WorldRenderer&&) noexcept;
  GlRenderer& gl();
  void render(const World3D& world, const Camera& camera, RenderOutput* out);
  void render_ids(const World3D& world, const Camera& camera, ImageU16* seg);  // GlRenderer::render_ids

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relnav
