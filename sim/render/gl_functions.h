// The OSMesa driver and the OpenGL entry points the renderer uses. Private to
// sim/render/render_gl.cpp: it pulls in the GL headers.
//
// Why a table and not direct calls: libOSMesa and libGL (GLVND) both export gl*
// symbols, and a process that links both would bind direct calls to whichever
// comes first. The pointers OSMesa returns are its own dispatch stubs.
//
// Why several copies of the driver: llvmpipe keeps one rasteriser per process
// copy of the library and rasterises every context's frames under one mutex, so
// two threads rendering through one copy take turns (docs/task-3d.md,
// "Rendering"). A thread that renders while another thread holds a
// driver gets a private copy of libOSMesa, loaded with dlmopen into its own link
// namespace (own globals, own rasteriser); its images are bitwise those of the
// process's own copy. RELNAV_GL_PRIVATE_DRIVERS=0 turns the copies off (every
// thread then shares the process's driver); when a copy cannot be loaded (glibc
// allows 15 extra namespaces, fewer when static TLS runs out) threads share the
// least used driver, which is slower, never wrong.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES  // declarations only: decltype needs them, nothing links to them
#endif
#include <GL/osmesa.h>

namespace relnav::gl {

// X(Name) -> member `Name` of the type of ::glName.
#define RELNAV_GL_FUNCTIONS(X)                                                         \
  X(GetError) X(GetIntegerv) X(Enable) X(Disable) X(CullFace) X(FrontFace) X(Viewport) \
  X(PixelStorei) X(ReadBuffer) X(ReadPixels)                                           \
  X(GenFramebuffers) X(BindFramebuffer)                                               \
  X(FramebufferRenderbuffer) X(CheckFramebufferStatus) X(DrawBuffers)                  \
  X(GenRenderbuffers) X(BindRenderbuffer) X(RenderbufferStorage)                       \
  X(ClearBufferfv) X(ClearBufferuiv)                                                   \
  X(GenBuffers) X(BindBuffer) X(BufferData)                                           \
  X(GenVertexArrays) X(BindVertexArray)                                               \
  X(EnableVertexAttribArray) X(VertexAttribPointer) X(DrawElements)                    \
  X(CreateShader) X(ShaderSource) X(CompileShader) X(GetShaderiv)                      \
  X(GetShaderInfoLog) X(DeleteShader) X(CreateProgram) X(AttachShader)                 \
  X(LinkProgram) X(GetProgramiv) X(GetProgramInfoLog)                                 \
  X(UseProgram) X(GetUniformLocation)                                                  \
  X(Uniform1f) X(Uniform1ui) X(Uniform3fv) X(UniformMatrix3fv) X(UniformMatrix4fv)

// X(Name) -> member `Name` of the type of ::OSMesaName.
#define RELNAV_OSMESA_FUNCTIONS(X) \
  X(CreateContextAttribs) X(MakeCurrent) X(GetCurrentContext) X(DestroyContext) X(GetProcAddress)

// One loaded copy of the driver.
struct Functions {
#define RELNAV_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
  RELNAV_GL_FUNCTIONS(RELNAV_GL_MEMBER)
#undef RELNAV_GL_MEMBER
  struct {
#define RELNAV_OSMESA_MEMBER(name) decltype(&::OSMesa##name) name = nullptr;
    RELNAV_OSMESA_FUNCTIONS(RELNAV_OSMESA_MEMBER)
#undef RELNAV_OSMESA_MEMBER
  } osmesa;
};

// The driver the calling thread renders with, held while the lease lives. Every
// lease taken on one thread gets the same driver. Take it, use it and drop it on
// one thread (as GlRenderer is used). Throws std::runtime_error when the
// process's own libOSMesa lacks an entry point.
class DriverLease {
 public:
  DriverLease();
  ~DriverLease();
  DriverLease(const DriverLease&) = delete;
  DriverLease& operator=(const DriverLease&) = delete;

  const Functions& functions() const { return *functions_; }
  // 0 = the process's own libOSMesa, 1, 2, ... = private copies.
  int instance() const { return instance_; }

 private:
  const Functions* functions_ = nullptr;
  int instance_ = -1;
};

// How many private copies are loaded now (for tests and benchmarks).
int private_driver_count();

}  // namespace relnav::gl
