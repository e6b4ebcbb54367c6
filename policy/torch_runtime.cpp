#include "policy/torch_runtime.h"

#include <malloc.h>
#include <torch/torch.h>

#include <mutex>
#include <string>

#include "sim/env/thread_pool.h"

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

namespace {

// LibTorch 1.13 flags scatter_reduce (our scatter max, policy/scatter.cpp) as
// beta on first use; users would read it as a fault. Everything else still
// reaches the default handler.
class QuietBetaNotices : public c10::WarningHandler {
 public:
  void process(const c10::SourceLocation& where, const std::string& msg, const bool verbatim) override {
    if (msg.find("scatter_reduce() is in beta") != std::string::npos) return;
    c10::WarningHandler::process(where, msg, verbatim);
  }
};

}  // namespace

void quiet_known_warnings() {
  static QuietBetaNotices handler;
  static std::once_flag once;
  std::call_once(once, [] { c10::Warning::set_warning_handler(&handler); });
}

void set_torch_threads(int n) {
  keep_freed_memory();
  quiet_known_warnings();
  torch::set_num_threads(n > 0 ? n : num_cores());
}

}  // namespace relnav
