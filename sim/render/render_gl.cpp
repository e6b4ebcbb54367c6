#include "sim/render/render_gl.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim/render/gl_functions.h"

namespace relnav {
namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
uniform vec3 u_eye;
uniform vec3 u_forward;
out vec3 v_normal;
out vec3 v_to_eye;
out float v_depth;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_normal = u_normal_matrix * a_normal;
  v_to_eye = u_eye - world.xyz;
  // Linear in world space, so perspective-correct interpolation makes it exact
  // on every plane: no z-buffer linearisation and no near/far precision loss.
  v_depth = dot(world.xyz - u_eye, u_forward);
  gl_Position = u_view_proj * world;
}
)";

const char* const kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_to_eye;
in float v_depth;
uniform vec3 u_colour;
uniform vec3 u_to_light;
uniform float u_ambient;
uniform float u_diffuse;
uniform uint u_instance;
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out uint o_seg;
layout(location = 2) out float o_depth;
void main() {
  vec3 n = normalize(v_normal);
  // Light the side that faces the camera, whatever the mesh's winding.
  if (dot(n, v_to_eye) < 0.0) n = -n;
  float lambert = max(dot(n, u_to_light), 0.0);
  o_rgb = vec4(u_colour * (u_ambient + u_diffuse * lambert), 1.0);
  o_seg = u_instance;
  o_depth = v_depth;
}
)";

// The segmentation alone: gl_Position as kVertexShader computes it, so the
// depth test keeps the same surfaces, and no shading.
const char* const kIdVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_view_proj;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  gl_Position = u_view_proj * world;
}
)";

const char* const kIdFragmentShader = R"(#version 330 core
uniform uint u_instance;
layout(location = 0) out uint o_seg;
void main() { o_seg = u_instance; }
)";

// Creating and destroying contexts touches Mesa's process-wide state.
std::mutex& context_mutex() {
  static std::mutex m;
  return m;
}

std::string gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: {
      char buf[16];
      std::snprintf(buf, sizeof buf, "0x%04x", e);
      return buf;
    }
  }
}

void check_gl(const gl::Functions& f, const char* where) {
  const GLenum e = f.GetError();
  if (e == GL_NO_ERROR) return;
  while (f.GetError() != GL_NO_ERROR) {
  }  // drop queued errors so the next check reports its own
  throw std::runtime_error(std::string("GlRenderer: ") + gl_error_name(e) + " in " + where);
}

// Info logs are multi-line; exceptions here carry one line.
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\0')) s.pop_back();
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s;
}

GLuint compile_shader(const gl::Functions& f, GLenum type, const char* source, const char* name) {
  const GLuint s = f.CreateShader(type);
  f.ShaderSource(s, 1, &source, nullptr);
  f.CompileShader(s);
  GLint ok = GL_FALSE;
  f.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[1024] = {};
    f.GetShaderInfoLog(s, sizeof log, nullptr, log);
    f.DeleteShader(s);
    throw std::runtime_error(std::string("GlRenderer: ") + name + " shader does not compile: " +
                             one_line(log));
  }
  return s;
}

// max_size 0: not known yet (no context), only positivity is checked.
void check_size(int width, int height, int max_size) {
  if (width >= 1 && height >= 1 && (max_size == 0 || (width <= max_size && height <= max_size)))
    return;
  throw std::invalid_argument(
      "GlRenderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
      " is invalid (each side must be " +
      (max_size ? "1.." + std::to_string(max_size) : std::string("at least 1")) + ")");
}

using Vec3d = std::array<double, 3>;
Vec3d to_d(const Vec3f& v) { return {v[0], v[1], v[2]}; }
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3d scaled(const Vec3d& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
bool finite(const Vec3f& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Cofactor matrix of the model's upper 3x3 (= det * inverse transpose): it maps
// normals correctly under any affine model, needs no division, and the shader
// normalises anyway (and picks the side facing the camera, so det < 0 is fine).
std::array<float, 9> normal_matrix(const Mat4f& m) {
  auto a = [&](int r, int c) { return m[c * 4 + r]; };  // column-major
  std::array<float, 9> n{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      n[c * 3 + r] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
    }
  return n;
}

struct GpuPart {
  GLsizei index_count = 0;
  size_t index_offset_bytes = 0;
  std::array<float, 3> colour{};
};

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  std::vector<GpuPart> parts;
  GLsizei index_count = 0;       // all parts', which lie back to back from offset 0
  bool cull_back_faces = false;  // Mesh::closed
  Box3 bounds;                   // bounds_of(the mesh), for the draw order
};

// The square of the distance from `eye` to the farthest corner of the mesh's
// box placed by `model`: small near things come first, the room's floor and
// walls (whose far corners are far) last.
float far_corner_distance2(const GpuMesh& mesh, const Mat4f& model, const float eye[3]) {
  float best = 0;
  for (int c = 0; c < 8; ++c) {
    const Box3& b = mesh.bounds;
    const float p[3] = {(c & 1) ? b.max[0] : b.min[0], (c & 2) ? b.max[1] : b.min[1],
                        (c & 4) ? b.max[2] : b.min[2]};
    float d2 = 0;
    for (int r = 0; r < 3; ++r) {
      const float w = model[r] * p[0] + model[4 + r] * p[1] + model[8 + r] * p[2] + model[12 + r];
      d2 += (w - eye[r]) * (w - eye[r]);
    }
    best = std::max(best, d2);
  }
  return best;
}

// Whether the mesh's box placed by `model` lies wholly outside one plane of the
// view frustum, whose clip coordinates are linear in the point, so a plane that
// has all 8 corners outside has the whole box outside. The margin keeps a box
// that float rounding on the GPU could bring inside.
bool outside_frustum(const GpuMesh& mesh, const Mat4f& model, const Mat4f& view_proj) {
  int outside[6] = {0, 0, 0, 0, 0, 0};  // x > w, x < -w, y > w, y < -w, z > w, z < -w
  for (int c = 0; c < 8; ++c) {
    const Box3& b = mesh.bounds;
    const double p[3] = {(c & 1) ? b.max[0] : b.min[0], (c & 2) ? b.max[1] : b.min[1],
                         (c & 4) ? b.max[2] : b.min[2]};
    double world[4] = {0, 0, 0, 1};
    for (int r = 0; r < 3; ++r)
      world[r] = double(model[r]) * p[0] + double(model[4 + r]) * p[1] + double(model[8 + r]) * p[2] + model[12 + r];
    double clip[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) clip[r] += double(view_proj[k * 4 + r]) * world[k];
    const double w = clip[3];
    for (int axis = 0; axis < 3; ++axis) {
      const double v = clip[axis], margin = 1e-4 * (std::abs(v) + std::abs(w)) + 1e-6;
      outside[2 * axis] += v - w > margin;
      outside[2 * axis + 1] += -v - w > margin;
    }
  }
  for (int k : outside)
    if (k == 8) return true;
  return false;
}

float det3(const Mat4f& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

}  // namespace

struct GlRenderer::Impl {
  gl::DriverLease driver;  // this thread's copy of the driver
  const gl::Functions& f;
  OSMesaContext ctx = nullptr;
  unsigned char dummy_buffer[4] = {};  // OSMesa needs a default framebuffer; we draw into the FBO
  int width = 0, height = 0, max_size = 0;
  GLuint fbo = 0, id_fbo = 0;  // id_fbo: the seg and z renderbuffers of fbo only
  GLuint rb_rgb = 0, rb_seg = 0, rb_depth = 0, rb_z = 0;
  GLuint program = 0, id_program = 0;
  GLint u_model = -1, u_normal_matrix = -1, u_view_proj = -1, u_eye = -1, u_forward = -1;
  GLint u_colour = -1, u_to_light = -1, u_ambient = -1, u_diffuse = -1, u_instance = -1;
  GLint id_u_model = -1, id_u_view_proj = -1, id_u_instance = -1;
  std::vector<GpuMesh> meshes;
  Lighting lighting;
  std::vector<std::pair<float, size_t>> order;  // render()'s draw order, storage reused
  bool frustum_culling = true;

  Impl() : f(driver.functions()) {}

  void make_current() {
    if (f.osmesa.GetCurrentContext() == ctx) return;
    if (!f.osmesa.MakeCurrent(ctx, dummy_buffer, GL_UNSIGNED_BYTE, 1, 1))
      throw std::runtime_error("GlRenderer: OSMesaMakeCurrent failed");
  }

  void create_context() {
    std::lock_guard<std::mutex> lock(context_mutex());
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx = f.osmesa.CreateContextAttribs(attribs, nullptr);
    if (!ctx)
      throw std::runtime_error(
          "GlRenderer: OSMesaCreateContextAttribs gave no OpenGL 3.3 core context");
  }

  void destroy_context() {
    if (!ctx) return;
    std::lock_guard<std::mutex> lock(context_mutex());
    // Unbind first: Mesa would otherwise flush the freed context on the thread's
    // next make-current.
    if (f.osmesa.GetCurrentContext() == ctx) f.osmesa.MakeCurrent(nullptr, nullptr, 0, 0, 0);
    f.osmesa.DestroyContext(ctx);
    ctx = nullptr;
  }

  GLuint link_program(const char* vertex, const char* fragment, const char* name) {
    const GLuint vs = compile_shader(f, GL_VERTEX_SHADER, vertex, "vertex");
    GLuint fs = 0;
    try {
      fs = compile_shader(f, GL_FRAGMENT_SHADER, fragment, "fragment");
    } catch (...) {
      f.DeleteShader(vs);
      throw;
    }
    const GLuint prog = f.CreateProgram();
    f.AttachShader(prog, vs);
    f.AttachShader(prog, fs);
    f.LinkProgram(prog);
    f.DeleteShader(vs);  // flagged only; the program keeps them alive
    f.DeleteShader(fs);
    GLint ok = GL_FALSE;
    f.GetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[1024] = {};
      f.GetProgramInfoLog(prog, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("GlRenderer: ") + name + " shader program does not link: " +
                               one_line(log));
    }
    return prog;
  }

  void build_program() {
    program = link_program(kVertexShader, kFragmentShader, "the");
    id_program = link_program(kIdVertexShader, kIdFragmentShader, "the id-only");
    auto loc = [&](GLuint prog, const char* name) {
      const GLint l = f.GetUniformLocation(prog, name);
      if (l < 0) throw std::runtime_error(std::string("GlRenderer: no uniform ") + name);
      return l;
    };
    u_model = loc(program, "u_model");
    u_normal_matrix = loc(program, "u_normal_matrix");
    u_view_proj = loc(program, "u_view_proj");
    u_eye = loc(program, "u_eye");
    u_forward = loc(program, "u_forward");
    u_colour = loc(program, "u_colour");
    u_to_light = loc(program, "u_to_light");
    u_ambient = loc(program, "u_ambient");
    u_diffuse = loc(program, "u_diffuse");
    u_instance = loc(program, "u_instance");
    id_u_model = loc(id_program, "u_model");
    id_u_view_proj = loc(id_program, "u_view_proj");
    id_u_instance = loc(id_program, "u_instance");
    check_gl(f, "building the shader programs");
  }

  // Attaches freshly allocated renderbuffers: in a core context a name becomes
  // an object only when first bound, so storage comes before attaching.
  void build_framebuffer(int w, int h) {
    GLuint rbs[4];
    f.GenRenderbuffers(4, rbs);
    rb_rgb = rbs[0];
    rb_seg = rbs[1];
    rb_depth = rbs[2];
    rb_z = rbs[3];
    allocate_storage(w, h);
    f.GenFramebuffers(1, &fbo);
    f.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_rgb);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, rb_seg);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, rb_depth);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_z);
    const GLenum draw[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    f.DrawBuffers(3, draw);
    f.GenFramebuffers(1, &id_fbo);
    f.BindFramebuffer(GL_FRAMEBUFFER, id_fbo);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_seg);
    f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_z);
    const GLenum id_draw[1] = {GL_COLOR_ATTACHMENT0};
    f.DrawBuffers(1, id_draw);
    check_gl(f, "creating the framebuffers");
    check_complete();
  }

  void allocate_storage(int w, int h) {
    const std::pair<GLuint, GLenum> storage[4] = {
        {rb_rgb, GL_RGBA8}, {rb_seg, GL_R16UI}, {rb_depth, GL_R32F}, {rb_z, GL_DEPTH_COMPONENT24}};
    for (const auto& [rb, format] : storage) {
      f.BindRenderbuffer(GL_RENDERBUFFER, rb);
      f.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    }
    check_gl(f, "allocating the framebuffer");
    width = w;
    height = h;
  }

  void check_complete() {
    for (const GLuint fb : {fbo, id_fbo}) {
      f.BindFramebuffer(GL_FRAMEBUFFER, fb);
      const GLenum status = f.CheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "GlRenderer: framebuffer incomplete (status 0x%04x)", status);
        throw std::runtime_error(buf);
      }
    }
  }

  // The items to draw, in render()'s order (into `order`).
  void sort_visible(const std::vector<DrawItem>& items, const Mat4f& vp, const float eye[3]) {
    for (size_t i = 0; i < items.size(); ++i)
      if (items[i].mesh < 0 || items[i].mesh >= static_cast<int>(meshes.size()))
        throw std::out_of_range("GlRenderer::render: draw item " + std::to_string(i) + " has mesh handle " +
                                std::to_string(items[i].mesh) + " but " + std::to_string(meshes.size()) +
                                " meshes are uploaded");
    // Near things first: the depth test then rejects what they hide before it
    // is shaded, which halves the fragment work of the standard scene. Only
    // exact depth ties depend on the order (the first drawn wins); the order
    // is a pure function of the inputs, so images stay bitwise reproducible.
    // What lies outside the view is not drawn (it would draw nothing).
    order.clear();
    for (size_t i = 0; i < items.size(); ++i)
      if (!meshes[items[i].mesh].parts.empty() &&
          !(frustum_culling && outside_frustum(meshes[items[i].mesh], items[i].model, vp)))
        order.emplace_back(far_corner_distance2(meshes[items[i].mesh], items[i].model, eye), i);
    std::sort(order.begin(), order.end());
  }

  // Draws `order`'s items; draw(item, mesh) sets the item's uniforms and draws
  // its mesh, whose VAO is bound.
  template <typename Draw>
  void draw_sorted(const std::vector<DrawItem>& items, Draw draw) {
    // The projection flips y, which turns counter-clockwise (outside) faces
    // clockwise on screen; a mirroring model matrix turns them back.
    bool culling = false;
    GLenum front = 0;
    for (const auto& [distance2, index] : order) {
      const DrawItem& item = items[index];
      const GpuMesh& mesh = meshes[item.mesh];
      if (mesh.cull_back_faces != culling) {
        culling = mesh.cull_back_faces;
        culling ? f.Enable(GL_CULL_FACE) : f.Disable(GL_CULL_FACE);
      }
      if (culling) {
        const GLenum want = det3(item.model) > 0 ? GL_CW : GL_CCW;
        if (want != front) f.FrontFace(front = want);
      }
      f.BindVertexArray(mesh.vao);
      draw(item, mesh);
    }
    f.BindVertexArray(0);
    if (culling) f.Disable(GL_CULL_FACE);
  }
};

GlRenderer::GlRenderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  check_size(width, height, 0);
  Impl& m = *impl_;
  m.create_context();
  try {
    m.make_current();
    GLint rb_max = 0, vp_max[2] = {0, 0};
    m.f.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb_max);
    m.f.GetIntegerv(GL_MAX_VIEWPORT_DIMS, vp_max);
    m.max_size = std::min({rb_max, vp_max[0], vp_max[1]});
    check_size(width, height, m.max_size);
    m.f.Enable(GL_DEPTH_TEST);
    m.f.CullFace(GL_BACK);
    m.f.PixelStorei(GL_PACK_ALIGNMENT, 1);  // tight RGB rows
    m.build_program();
    m.build_framebuffer(width, height);
  } catch (...) {
    m.destroy_context();
    throw;
  }
}

GlRenderer::~GlRenderer() {
  if (impl_) impl_->destroy_context();  // frees every GL object of the context
}

GlRenderer::GlRenderer(GlRenderer&&) noexcept = default;

GlRenderer& GlRenderer::operator=(GlRenderer&& o) noexcept {
  if (this != &o) {
    if (impl_) impl_->destroy_context();
    impl_ = std::move(o.impl_);
  }
  return *this;
}

int GlRenderer::width() const { return impl_->width; }
int GlRenderer::driver_instance() const { return impl_->driver.instance(); }
int GlRenderer::height() const { return impl_->height; }
int GlRenderer::mesh_count() const { return static_cast<int>(impl_->meshes.size()); }
const Lighting& GlRenderer::lighting() const { return impl_->lighting; }

void GlRenderer::resize(int width, int height) {
  Impl& m = *impl_;
  check_size(width, height, m.max_size);
  if (width == m.width && height == m.height) return;
  m.make_current();
  m.allocate_storage(width, height);
  m.check_complete();
}

void GlRenderer::set_lighting(const Lighting& lighting) {
  const Vec3d d = to_d(lighting.direction);
  if (!finite(lighting.direction) || dot(d, d) == 0)
    throw std::invalid_argument("GlRenderer: light direction must be finite and non-zero");
  impl_->lighting = lighting;
}

int GlRenderer::upload_mesh(const Mesh& mesh) {
  Impl& m = *impl_;
  std::vector<float> vertices;  // interleaved position, normal
  std::vector<uint32_t> indices;
  GpuMesh gpu;
  gpu.cull_back_faces = mesh.closed;
  gpu.bounds = bounds_of(mesh);
  for (size_t p = 0; p < mesh.parts.size(); ++p) {
    const MeshPart& part = mesh.parts[p];
    const std::string where = "GlRenderer::upload_mesh: mesh '" + mesh.name + "' part " +
                              std::to_string(p) + " ('" + part.material + "') ";
    if (part.normals.size() != part.positions.size())
      throw std::invalid_argument(where + "has " + std::to_string(part.normals.size()) +
                                  " normals for " + std::to_string(part.positions.size()) +
                                  " positions");
    if (part.indices.size() % 3 != 0)
      throw std::invalid_argument(where + "has " + std::to_string(part.indices.size()) +
                                  " indices, not a multiple of 3");
    for (uint32_t i : part.indices)
      if (i >= part.positions.size())
        throw std::invalid_argument(where + "has index " + std::to_string(i) + " past its " +
                                    std::to_string(part.positions.size()) + " positions");
    if (part.indices.empty()) continue;
    // One buffer pair per mesh: rebase each part's indices onto its vertices.
    const size_t base = vertices.size() / 6;
    if (base + part.positions.size() > std::numeric_limits<uint32_t>::max())
      throw std::invalid_argument(where + "pushes the mesh past 2^32 vertices");
    for (size_t v = 0; v < part.positions.size(); ++v) {
      vertices.insert(vertices.end(), part.positions[v].begin(), part.positions[v].end());
      vertices.insert(vertices.end(), part.normals[v].begin(), part.normals[v].end());
    }
    GpuPart gp;
    gp.index_count = static_cast<GLsizei>(part.indices.size());
    gp.index_offset_bytes = indices.size() * sizeof(uint32_t);
    gpu.index_count += gp.index_count;
    gp.colour = part.colour;
    for (uint32_t i : part.indices) indices.push_back(static_cast<uint32_t>(base + i));
    gpu.parts.push_back(gp);
  }

  m.make_current();
  const gl::Functions& f = m.f;
  f.GenVertexArrays(1, &gpu.vao);
  f.BindVertexArray(gpu.vao);
  f.GenBuffers(1, &gpu.vbo);
  f.GenBuffers(1, &gpu.ibo);
  f.BindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
  f.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  f.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ibo);  // recorded in the VAO
  f.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
               indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = 6 * sizeof(float);
  f.EnableVertexAttribArray(0);
  f.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  f.EnableVertexAttribArray(1);
  f.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  f.BindVertexArray(0);
  check_gl(f, "upload_mesh");
  m.meshes.push_back(std::move(gpu));
  return static_cast<int>(m.meshes.size()) - 1;
}

namespace {

// The camera's view-projection matrix (y negated: GL rows then come out top
// row first, as the images store them, so the readbacks need no flip), its
// eye and unit forward. std::invalid_argument on a bad camera.
struct Frame {
  Mat4f view_proj{};
  float eye[3] = {0, 0, 0};
  float forward[3] = {0, 0, 0};
};

Frame camera_frame(const Camera& cam, int width, int height) {
  // In double so the matrices are as exact as float allows.
  if (!finite(cam.position) || !finite(cam.forward) || !finite(cam.up))
    throw std::invalid_argument("GlRenderer::render: camera position/forward/up must be finite");
  if (!(cam.hfov_deg > 0 && cam.hfov_deg < 180))
    throw std::invalid_argument("GlRenderer::render: hfov_deg " + std::to_string(cam.hfov_deg) +
                                " is outside (0, 180)");
  if (!(cam.near_m > 0 && cam.far_m > cam.near_m && std::isfinite(cam.far_m)))
    throw std::invalid_argument("GlRenderer::render: need 0 < near_m < far_m, got near_m " +
                                std::to_string(cam.near_m) + ", far_m " +
                                std::to_string(cam.far_m));
  const Vec3d fw0 = to_d(cam.forward);
  const double fw_len = std::sqrt(dot(fw0, fw0));
  if (fw_len == 0) throw std::invalid_argument("GlRenderer::render: camera forward is zero");
  const Vec3d fw = scaled(fw0, 1 / fw_len);
  const Vec3d right0 = cross(fw, to_d(cam.up));
  const double right_len = std::sqrt(dot(right0, right0));
  const Vec3d up0 = to_d(cam.up);
  if (!(right_len > 1e-9 * std::sqrt(dot(up0, up0))))
    throw std::invalid_argument("GlRenderer::render: camera up is zero or parallel to forward");
  const Vec3d right = scaled(right0, 1 / right_len);
  const Vec3d up = cross(right, fw);
  const Vec3d eye = to_d(cam.position);

  // The y flip also mirrors the winding; culling accounts for it.
  const double n = cam.near_m, fa = cam.far_m;
  const double sx = 1 / std::tan(cam.hfov_deg * M_PI / 360);
  const double sy = sx * width / height;
  const double view[3][4] = {{right[0], right[1], right[2], -dot(right, eye)},
                             {up[0], up[1], up[2], -dot(up, eye)},
                             {-fw[0], -fw[1], -fw[2], dot(fw, eye)}};
  const double a = (fa + n) / (n - fa), b = 2 * fa * n / (n - fa);
  Frame fr;
  for (int c = 0; c < 4; ++c) {
    fr.view_proj[c * 4 + 0] = static_cast<float>(sx * view[0][c]);
    fr.view_proj[c * 4 + 1] = static_cast<float>(-sy * view[1][c]);
    fr.view_proj[c * 4 + 2] = static_cast<float>(a * view[2][c] + (c == 3 ? b : 0));
    fr.view_proj[c * 4 + 3] = static_cast<float>(-view[2][c]);
  }
  for (int k = 0; k < 3; ++k) {
    fr.eye[k] = cam.position[k];
    fr.forward[k] = static_cast<float>(fw[k]);
  }
  return fr;
}

}  // namespace

void GlRenderer::render(const Camera& cam, const std::vector<DrawItem>& items,
                        RenderOutput* out) {
  Impl& m = *impl_;
  const gl::Functions& f = m.f;
  if (!out) throw std::invalid_argument("GlRenderer::render: out is null");
  const Frame fr = camera_frame(cam, m.width, m.height);
  m.sort_visible(items, fr.view_proj, fr.eye);

  const Lighting& L = m.lighting;
  const Vec3d ld = to_d(L.direction);
  const Vec3d to_light = scaled(ld, -1 / std::sqrt(dot(ld, ld)));
  const float to_light_f[3] = {float(to_light[0]), float(to_light[1]), float(to_light[2])};

  m.make_current();
  f.BindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  f.Viewport(0, 0, m.width, m.height);
  const float bg[4] = {L.background[0], L.background[1], L.background[2], 1};
  const GLuint no_id[4] = {0, 0, 0, 0};
  const float no_depth[4] = {0, 0, 0, 0}, far_z = 1;
  f.ClearBufferfv(GL_COLOR, 0, bg);
  f.ClearBufferuiv(GL_COLOR, 1, no_id);
  f.ClearBufferfv(GL_COLOR, 2, no_depth);
  f.ClearBufferfv(GL_DEPTH, 0, &far_z);

  f.UseProgram(m.program);
  f.UniformMatrix4fv(m.u_view_proj, 1, GL_FALSE, fr.view_proj.data());
  f.Uniform3fv(m.u_eye, 1, fr.eye);
  f.Uniform3fv(m.u_forward, 1, fr.forward);
  f.Uniform3fv(m.u_to_light, 1, to_light_f);
  f.Uniform1f(m.u_ambient, L.ambient);
  f.Uniform1f(m.u_diffuse, L.diffuse);
  m.draw_sorted(items, [&](const DrawItem& item, const GpuMesh& mesh) {
    const std::array<float, 9> nm = normal_matrix(item.model);
    f.UniformMatrix4fv(m.u_model, 1, GL_FALSE, item.model.data());
    f.UniformMatrix3fv(m.u_normal_matrix, 1, GL_FALSE, nm.data());
    f.Uniform1ui(m.u_instance, item.instance_id);
    for (const GpuPart& part : mesh.parts) {
      f.Uniform3fv(m.u_colour, 1, part.colour.data());
      f.DrawElements(GL_TRIANGLES, part.index_count, GL_UNSIGNED_INT,
                     reinterpret_cast<const void*>(part.index_offset_bytes));
    }
  });

  out->rgb.resize(m.height, m.width, 3);
  out->seg.resize(m.height, m.width, 1);
  out->depth.resize(m.height, m.width, 1);
  f.ReadBuffer(GL_COLOR_ATTACHMENT0);
  f.ReadPixels(0, 0, m.width, m.height, GL_RGB, GL_UNSIGNED_BYTE, out->rgb.data.data());
  f.ReadBuffer(GL_COLOR_ATTACHMENT1);
  f.ReadPixels(0, 0, m.width, m.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT, out->seg.data.data());
  f.ReadBuffer(GL_COLOR_ATTACHMENT2);
  f.ReadPixels(0, 0, m.width, m.height, GL_RED, GL_FLOAT, out->depth.data.data());
  check_gl(f, "render");
}

void GlRenderer::render_ids(const Camera& cam, const std::vector<DrawItem>& items, ImageU16* seg) {
  Impl& m = *impl_;
  const gl::Functions& f = m.f;
  if (!seg) throw std::invalid_argument("GlRenderer::render_ids: seg is null");
  const Frame fr = camera_frame(cam, m.width, m.height);
  m.sort_visible(items, fr.view_proj, fr.eye);

  m.make_current();
  f.BindFramebuffer(GL_FRAMEBUFFER, m.id_fbo);
  f.Viewport(0, 0, m.width, m.height);
  const GLuint no_id[4] = {0, 0, 0, 0};
  const float far_z = 1;
  f.ClearBufferuiv(GL_COLOR, 0, no_id);
  f.ClearBufferfv(GL_DEPTH, 0, &far_z);
  f.UseProgram(m.id_program);
  f.UniformMatrix4fv(m.id_u_view_proj, 1, GL_FALSE, fr.view_proj.data());
  m.draw_sorted(items, [&](const DrawItem& item, const GpuMesh& mesh) {
    f.UniformMatrix4fv(m.id_u_model, 1, GL_FALSE, item.model.data());
    f.Uniform1ui(m.id_u_instance, item.instance_id);
    f.DrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
  });

  seg->resize(m.height, m.width, 1);
  f.ReadBuffer(GL_COLOR_ATTACHMENT0);
  f.ReadPixels(0, 0, m.width, m.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT, seg->data.data());
  check_gl(f, "render_ids");
}

void GlRenderer::set_frustum_culling(bool on) { impl_->frustum_culling = on; }
int GlRenderer::last_drawn_items() const { return static_cast<int>(impl_->order.size()); }

int loaded_driver_copies() { return gl::private_driver_count(); }

}  // namespace relnav
