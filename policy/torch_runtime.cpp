#include "policy/torch_runtime.h"

#include <malloc.h>
#include <torch/torch.h>

#include <mutex>

#include "sim/thread_pool.h"

namespace relnav {

void keep_freed_memory() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Non-main arenas still fall back to mmap when their heap cannot grow, so
    // M_MMAP_MAX = 0 never makes an allocation fail that would have succeeded.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
  });
}

void set_torch_threads(int n) {
  keep_freed_memory();
  torch::set_num_threads(n > 0 ? n : num_cores());
}

}  // namespace relnav
