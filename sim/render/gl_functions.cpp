#include "sim/render/gl_functions.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace relnav::gl {
namespace {

// glibc has 16 link namespaces; leave some to the rest of the process.
constexpr int kMaxPrivateCopies = 8;

// llvmpipe's own rasteriser threads cost more than they gain at 128 x 128; each
// copy reads the variable when its first context is made. A user's setting wins.
constexpr const char* kRasteriserThreads = "LP_NUM_THREADS";

void load_gl(Functions& f, const char* copy) {
#define RELNAV_GL_LOAD(name)                                                                 \
  f.name = reinterpret_cast<decltype(f.name)>(f.osmesa.GetProcAddress("gl" #name));          \
  if (!f.name)                                                                               \
    throw std::runtime_error(std::string("render_gl: OSMesaGetProcAddress found no gl" #name \
                                         " in ") + copy);
  RELNAV_GL_FUNCTIONS(RELNAV_GL_LOAD)
#undef RELNAV_GL_LOAD
}

struct Driver {
  Functions f;
  // The copy's libc sets up its per-thread locale tables only on threads it
  // started itself; every other thread must call this before the copy runs
  // (LLVM's regex and Mesa's parsers use ctype). Null for the process's own.
  void (*init_thread)() = nullptr;
  std::thread::id holder;  // the thread whose leases it serves, while leases > 0
  int leases = 0;
};

Functions load_process_driver() {
  setenv(kRasteriserThreads, "0", /*overwrite=*/0);
  Functions f;
#define RELNAV_OSMESA_LINKED(name) f.osmesa.name = &::OSMesa##name;
  RELNAV_OSMESA_FUNCTIONS(RELNAV_OSMESA_LINKED)
#undef RELNAV_OSMESA_LINKED
  load_gl(f, "the process's libOSMesa");
  return f;
}

// nullptr when this process can't have another copy (dlmopen refused it).
std::unique_ptr<Driver> load_private_copy() {
  // The same file the process linked, so every copy draws the same pixels.
  Dl_info info{};
  const char* file = "libOSMesa.so.8";
  if (dladdr(reinterpret_cast<void*>(&::OSMesaCreateContextAttribs), &info) && info.dli_fname &&
      std::strstr(info.dli_fname, "OSMesa"))
    file = info.dli_fname;
  void* lib = dlmopen(LM_ID_NEWLM, file, RTLD_NOW | RTLD_LOCAL);
  if (!lib) return nullptr;
  // The copy has its own libc and its own snapshot of the environment; set it
  // there. Mesa's shader disk cache looks up the user through NSS, which crashes
  // in a secondary namespace, and llvmpipe compiles fast enough without it.
  using SetEnv = int (*)(const char*, const char*, int);
  const auto copy_setenv = reinterpret_cast<SetEnv>(dlsym(lib, "setenv"));
  if (!copy_setenv) return nullptr;  // leaked: a namespace can't be unloaded reliably
  const auto init_thread = reinterpret_cast<void (*)()>(dlsym(lib, "__ctype_init"));
  if (!init_thread) return nullptr;
  copy_setenv(kRasteriserThreads, "0", 0);
  copy_setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  auto d = std::make_unique<Driver>();
  d->init_thread = init_thread;
#define RELNAV_OSMESA_DLSYM(name)                                                          \
  d->f.osmesa.name = reinterpret_cast<decltype(d->f.osmesa.name)>(dlsym(lib, "OSMesa" #name)); \
  if (!d->f.osmesa.name) return nullptr;
  RELNAV_OSMESA_FUNCTIONS(RELNAV_OSMESA_DLSYM)
#undef RELNAV_OSMESA_DLSYM
  load_gl(d->f, file);
  return d;
}

bool private_copies_enabled() {
  const char* v = std::getenv("RELNAV_GL_PRIVATE_DRIVERS");
  return !(v && std::strcmp(v, "0") == 0);
}

struct Pool {
  std::mutex mutex;
  std::vector<std::unique_ptr<Driver>> drivers;  // [0] = the process's own; never shrinks
  bool no_more_copies = false;
};

Pool& pool() {
  static Pool* p = new Pool;  // never destroyed: leases may end during static destruction
  return *p;
}

}  // namespace

DriverLease::DriverLease() {
  Pool& p = pool();
  std::lock_guard<std::mutex> lock(p.mutex);
  if (p.drivers.empty()) {
    auto d = std::make_unique<Driver>();
    d->f = load_process_driver();
    p.drivers.push_back(std::move(d));
  }
  const std::thread::id me = std::this_thread::get_id();
  int pick = private_copies_enabled() ? -1 : 0;
  for (size_t i = 0; i < p.drivers.size() && pick < 0; ++i)
    if (p.drivers[i]->leases > 0 && p.drivers[i]->holder == me) pick = static_cast<int>(i);
  for (size_t i = 0; i < p.drivers.size() && pick < 0; ++i)
    if (p.drivers[i]->leases == 0) pick = static_cast<int>(i);
  if (pick < 0 && !p.no_more_copies) {
    if (static_cast<int>(p.drivers.size()) > kMaxPrivateCopies) {
      p.no_more_copies = true;
    } else if (auto copy = load_private_copy()) {
      p.drivers.push_back(std::move(copy));
      pick = static_cast<int>(p.drivers.size()) - 1;
    } else {
      p.no_more_copies = true;
    }
  }
  if (pick < 0) {  // share the least used one
    pick = 0;
    for (size_t i = 1; i < p.drivers.size(); ++i)
      if (p.drivers[i]->leases < p.drivers[pick]->leases) pick = static_cast<int>(i);
  }
  Driver& d = *p.drivers[pick];
  if (d.leases++ == 0) d.holder = me;
  if (d.init_thread) {
    thread_local std::vector<bool> initialised;  // by driver index, for this thread
    if (initialised.size() <= static_cast<size_t>(pick)) initialised.resize(pick + 1, false);
    if (!initialised[pick]) {
      d.init_thread();
      initialised[pick] = true;
    }
  }
  functions_ = &d.f;
  instance_ = pick;
}

DriverLease::~DriverLease() {
  Pool& p = pool();
  std::lock_guard<std::mutex> lock(p.mutex);
  --p.drivers[instance_]->leases;
}

int private_driver_count() {
  Pool& p = pool();
  std::lock_guard<std::mutex> lock(p.mutex);
  return p.drivers.empty() ? 0 : static_cast<int>(p.drivers.size()) - 1;
}

}  // namespace relnav::gl
