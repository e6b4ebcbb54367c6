// The OpenGL entry points the OSMesa renderer uses, loaded through
// OSMesaGetProcAddress. Private to sim/render_gl.cpp: it pulls in the GL headers.
//
// Why a table and not direct calls: libOSMesa and libGL (GLVND) both export gl*
// symbols, and a process that links both would bind direct calls to whichever
// comes first. The pointers OSMesa returns are its own dispatch stubs, valid for
// every OSMesa context, so one table per process is enough.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES  // declarations only: decltype needs them, nothing links to them
#endif
#include <GL/osmesa.h>

namespace relnav::gl {

// X(Name) -> member `Name` of the type of ::glName.
#define RELNAV_GL_FUNCTIONS(X)                                                         \
  X(GetError) X(GetIntegerv) X(Enable) X(Viewport)                                    \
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

struct Functions {
#define RELNAV_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
  RELNAV_GL_FUNCTIONS(RELNAV_GL_MEMBER)
#undef RELNAV_GL_MEMBER
};

// Loads the table on first use (thread-safe); throws std::runtime_error naming
// the first entry point OSMesa does not provide.
const Functions& functions();

}  // namespace relnav::gl
