// Off-screen OpenGL renderer (OSMesa, llvmpipe): RGB, metric depth and instance
// segmentation from one draw of the scene.
//
//   GlRenderer r(128, 128);
//   const int shelf = r.upload_mesh(shelf_mesh);         // once per mesh
//   r.render(camera, {{shelf, model_matrix, /*instance_id=*/3}}, &out);
//
// Conventions (all three images are H x W, row 0 = top of the image):
//   rgb    8-bit, lit colour = part colour * (ambient + diffuse * max(0, n.l)),
//          written as is (no gamma encoding); background = Lighting::background.
//   depth  metres along the camera's view axis (eye-space z, not the distance to
//          the camera centre, not the raw z-buffer); 0 where nothing was drawn,
//          including geometry cut off by the near/far planes.
//   seg    DrawItem::instance_id of the surface seen at the pixel; 0 where nothing
//          was drawn, so give real instances ids >= 1.
// Pixels are sampled at their centres, one sample each (no anti-aliasing), so seg
// ids are never blended. Same inputs give bitwise identical images.
//
// Draw order and culling: items are drawn nearest first (by the far corner of
// each placed mesh's box), and meshes marked Mesh::closed have the faces turned
// away from the camera skipped. Neither changes an image except where two
// surfaces tie exactly in depth, and both keep images bitwise reproducible.
// Items whose placed box lies wholly outside the view are not drawn at all
// (frustum culling), which changes no pixel.
//
// Threads: an OSMesa context is current per thread. Create, use and destroy a
// GlRenderer on one thread; for parallel rendering give each thread its own
// renderer. Several renderers on one thread are fine (each call makes its own
// context current). Each thread renders through its own copy of the driver
// (see sim/render/gl_functions.h): llvmpipe serialises the rasterisation of all the
// contexts of one copy. Unless the environment already sets LP_NUM_THREADS, it
// is 0 for every copy: llvmpipe's own rasteriser threads cost more than they
// gain at 128 x 128.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/env/image.h"
#include "sim/asset/mesh.h"

namespace relnav {

// A pinhole camera; the image size is the renderer's. World units are metres.
struct Camera {
  Vec3f position{0, 0, 0};
  Vec3f forward{1, 0, 0};  // view direction, any length > 0
  Vec3f up{0, 0, 1};       // must not be parallel to forward
  float hfov_deg = 90;     // horizontal field of view, in (0, 180)
  float near_m = 0.01f;    // clip planes along the view axis, 0 < near_m < far_m
  float far_m = 100;
};

// One instance of an uploaded mesh.
struct DrawItem {
  int mesh = -1;             // handle from GlRenderer::upload_mesh
  Mat4f model = kIdentity4;  // mesh -> world
  uint16_t instance_id = 0;  // written to RenderOutput::seg
};

struct RenderOutput {
  ImageU8 rgb;    // H x W x 3
  ImageF32 depth; // H x W, metres along the view axis, 0 = nothing
  ImageU16 seg;   // H x W, instance id, 0 = nothing
};

// Ambient plus one directional (Lambert) light; both sides of a face are lit.
struct Lighting {
  Vec3f direction{0.3f, 0.2f, -1.0f};  // world direction the light travels, any length > 0
  float ambient = 0.35f;
  float diffuse = 0.65f;
  std::array<float, 3> background{0, 0, 0};  // rgb where nothing was drawn, in [0, 1]
};

class GlRenderer {
 public:
  // Creates the OpenGL 3.3+ core context and the off-screen framebuffer.
  // std::invalid_argument on a bad size, std::runtime_error when OSMesa or GL fail.
  GlRenderer(int width, int height);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;
  GlRenderer(GlRenderer&&) noexcept;             // the moved-from renderer may only
  GlRenderer& operator=(GlRenderer&&) noexcept;  // be destroyed or assigned to

  int width() const;
  int height() const;
  // Which copy of the driver this renderer's thread draws with: 0 = the
  // process's own libOSMesa, 1, 2, ... = private copies (sim/render/gl_functions.h).
  int driver_instance() const;
  // Reallocates the framebuffer; meshes stay uploaded. Same errors as the constructor.
  void resize(int width, int height);

  // Copies the mesh into GPU buffers once; returns its handle (0, 1, 2, ...).
  // std::invalid_argument when a part's normals, indices or index range are wrong.
  int upload_mesh(const Mesh& mesh);
  int mesh_count() const;

  void set_lighting(const Lighting& lighting);  // std::invalid_argument on a zero direction
  // Frustum culling is on by default; off draws every item, to check that
  // culling changes no image.
  void set_frustum_culling(bool on);
  int last_drawn_items() const;  // items the last render() drew
  const Lighting& lighting() const;

  // Draws `items` and reads back all three images into `out` (resized, storage
  // reused). std::invalid_argument on a bad camera, std::out_of_range on an
  // unknown mesh handle, std::runtime_error on a GL error.
  void render(const Camera& camera, const std::vector<DrawItem>& items, RenderOutput* out);
  // The seg image alone, bitwise as render() writes it (the same vertex
  // transform, draw order and culling), without shading or the RGB and depth
  // images: for counting what a view sees. Same errors as render().
  void render_ids(const Camera& camera, const std::vector<DrawItem>& items, ImageU16* seg);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// How many private copies of the driver this process has loaded (never falls).
int loaded_driver_copies();

}  // namespace relnav
