#include "sim/render/world_renderer.h"

#include <map>
#include <string>
#include <vector>

namespace relnav {

// ---------------------------------------------------------------------------

struct WorldRenderer::Impl {
  GlRenderer gl;
  std::map<std::string, int> meshes;  // catalog file + asset name -> handle
  std::vector<DrawItem> items;
  Impl(int w, int h) : gl(w, h) {}
  void collect(const World3D& world);  // items: every body of `world`, meshes uploaded on first use
};

WorldRenderer::WorldRenderer(int width, int height) : impl_(std::make_unique<Impl>(width, height)) {}
WorldRenderer::~WorldRenderer() = default;
WorldRenderer::WorldRenderer(WorldRenderer&&) noexcept = default;
WorldRenderer& WorldRenderer::operator=(WorldRenderer&&) noexcept = default;
GlRenderer& WorldRenderer::gl() { return impl_->gl; }

void WorldRenderer::Impl::collect(const World3D& world) {
  items.clear();
  const std::string prefix = world.catalog().file.string() + '\n';
  for (const BodyInfo& b : world.infos()) {
    const std::string key = prefix + b.category;
    auto it = meshes.find(key);
    if (it == meshes.end()) it = meshes.emplace(key, gl.upload_mesh(world.catalog().at(b.category).mesh)).first;
    items.push_back({it->second, world.body(b.id).model, static_cast<uint16_t>(b.id)});
  }
}

void WorldRenderer::render(const World3D& world, const Camera& camera, RenderOutput* out) {
  impl_->collect(world);
  impl_->gl.render(camera, impl_->items, out);
}

void WorldRenderer::render_ids(const World3D& world, const Camera& camera, ImageU16* seg) {
  impl_->collect(world);
  impl_->gl.render_ids(camera, impl_->items, seg);
}

}  // namespace relnav
