#include "sim/gl_functions.h"

#include <stdexcept>
#include <string>

namespace relnav::gl {
namespace {

Functions load() {
  Functions f;
#define RELNAV_GL_LOAD(name)                                                             \
  f.name = reinterpret_cast<decltype(f.name)>(OSMesaGetProcAddress("gl" #name));         \
  if (!f.name) throw std::runtime_error("render_gl: OSMesaGetProcAddress found no gl" #name);
  RELNAV_GL_FUNCTIONS(RELNAV_GL_LOAD)
#undef RELNAV_GL_LOAD
  return f;
}

}  // namespace

const Functions& functions() {
  // A throwing initialiser leaves the static uninitialised, so a later call retries.
  static const Functions f = load();
  return f;
}

}  // namespace relnav::gl
