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
};

WorldRenderer::WorldRenderer(int width, int height) : impl_(std::make_unique<Impl>(width, height)) {}
WorldRenderer::~WorldRenderer() = default;
WorldRenderer::WorldRenderer(WorldRenderer&&) noexcept = default;
WorldRenderer& WorldRenderer::operator=(WorldRenderer&&) noexcept = default;
GlRenderer& WorldRenderer::gl() { return impl_->gl; }

void WorldRenderer::render(const World3D& world, const Camera& camera, RenderOutput* out) {
  Impl& m = *impl_;
  m.items.clear();
  const std::string prefix = world.catalog().file.string() + '\n';
  for (const BodyInfo& b : world.infos()) {
    const std::string key = prefix + b.category;
    auto it = m.meshes.find(key);
    if (it == m.meshes.end())
      it = m.meshes.emplace(key, m.gl.upload_mesh(world.catalog().at(b.category).mesh)).first;
    m.items.push_back({it->second, world.body(b.id).model, static_cast<uint16_t>(b.id)});
  }
  m.gl.render(camera, m.items, out);
}

}  // namespace relnav
