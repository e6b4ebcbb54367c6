#include "policy/torch_runtime.h"

#include <c10/core/CPUAllocator.h>
#include <malloc.h>
#include <omp.h>
#include <sys/mman.h>
#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include "sim/base/thread_pool.h"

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

// LibTorch's CPU tensors come from malloc. With batch and graph sizes that
// change every step (episodes ending at different times, 0-75 distractors)
// the freed blocks rarely fit the next requests, and glibc's heap grew without
// bound while the bytes in use stayed flat (issue 14, class 10; figures in
// bench/results/README.md, "CPU runtime"). This pool keeps freed
// blocks by size class (4 per power of two, a request may take a block up to
// an octave larger) for reuse. Idle bytes are bounded by the larger of
// kIdleFloor and twice the peak live bytes (a step's forward and backward
// passes peak in different classes; a bound of 1x made training churn, see
// the same page); past the bound the blocks idle longest go back. Blocks from 1 MiB
// are mappings of their own, so one handed back returns to the system whole
// instead of leaving a hole in the heap.
class PooledCpuAllocator final : public c10::Allocator {
 public:
  static TensorPoolStats stats() {
    Pool& p = pool();
    std::lock_guard<std::mutex> lock(p.mu);
    return {p.live, p.idle, p.peak_live, p.obtained};
  }

  c10::DataPtr allocate(size_t n) const override {
    if (n == 0) return {nullptr, nullptr, &release, c10::Device(c10::DeviceType::CPU)};
    void* p = pool().take(n);
    return {p, p, &release, c10::Device(c10::DeviceType::CPU)};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &release; }

 private:
  static constexpr size_t kHeader = 64;  // c10's alignment, so the data stays aligned
  static constexpr size_t kIdleFloor = size_t{256} << 20;
  static constexpr size_t kPeakFactor = 2;
  static constexpr size_t kMapFrom = size_t{1} << 20;
  static constexpr uint32_t kFitClasses = 4;
  static constexpr int kSmallClasses = 4;  // 64, 128, 192, 256 bytes
  static constexpr int kMaxPow = 47;
  static constexpr int kClasses = kSmallClasses + (kMaxPow - 8) * 4;
  static constexpr uint32_t kUnpooled = ~uint32_t{0};

  struct Header {
    size_t bytes;
    uint32_t size_class;
  };

  // Size class of a request and the bytes it rounds up to; kUnpooled above 2^kMaxPow.
  static uint32_t class_of(size_t n, size_t* bytes) {
    if (n <= 256) {
      const size_t k = (std::max<size_t>(n, 1) + 63) / 64;
      *bytes = k * 64;
      return static_cast<uint32_t>(k - 1);
    }
    const int p = 63 - __builtin_clzll(static_cast<unsigned long long>(n - 1));  // n in (2^p, 2^(p+1)]
    if (p >= kMaxPow) {
      *bytes = (n + 63) / 64 * 64;
      return kUnpooled;
    }
    const size_t quarter = size_t{1} << (p - 2);
    const size_t k = (n + quarter - 1) / quarter;  // 5..8
    *bytes = k * quarter;
    return static_cast<uint32_t>(kSmallClasses + (p - 8) * 4 + static_cast<int>(k - 5));
  }

  struct IdleBlock {
    char* block;
    uint64_t freed_at;
  };

  struct Pool {
    std::mutex mu;
    // Per class, the most recently freed block at the back (taken first, it
    // is warm in cache) and the longest idle at the front (evicted first).
    std::array<std::deque<IdleBlock>, kClasses> free_blocks;
    size_t idle = 0, live = 0, peak_live = 0;
    uint64_t clock = 0, obtained = 0;

    void* take(size_t n) {
      size_t bytes = 0;
      const uint32_t c = class_of(n, &bytes);
      char* block = nullptr;
      {
        std::lock_guard<std::mutex> lock(mu);
        // A block up to one octave larger serves too: with fewer distinct
        // sizes in the pool, fewer idle blocks cover the working set.
        for (uint32_t k = c; c != kUnpooled && k < std::min<uint32_t>(c + kFitClasses + 1, kClasses); ++k) {
          if (free_blocks[k].empty()) continue;
          block = free_blocks[k].back().block;
          free_blocks[k].pop_back();
          bytes = header(block).bytes;
          idle -= bytes;
          break;
        }
        live += bytes;
        peak_live = std::max(peak_live, live);
      }
      if (block == nullptr) {
        block = static_cast<char*>(obtain(kHeader + bytes));
        if (block == nullptr) {
          std::lock_guard<std::mutex> lock(mu);
          live -= bytes;
          throw std::bad_alloc();
        }
        header(block) = Header{bytes, c};
        std::lock_guard<std::mutex> lock(mu);
        ++obtained;
      }
      return block + kHeader;
    }

    // Keeps the block for reuse; past the idle bound, hands back the blocks
    // idle longest, whatever their class, so a class no longer used does not
    // hold memory the working set needs.
    void give_back(void* data) {
      char* block = static_cast<char*>(data) - kHeader;
      const Header h = header(block);
      if (h.size_class == kUnpooled) {
        {
          std::lock_guard<std::mutex> lock(mu);
          live -= h.bytes;
        }
        dispose(block, kHeader + h.bytes);
        return;
      }
      std::vector<char*> evicted;
      {
        std::lock_guard<std::mutex> lock(mu);
        live -= h.bytes;
        free_blocks[h.size_class].push_back({block, ++clock});
        idle += h.bytes;
        const size_t bound = std::max(kIdleFloor, kPeakFactor * peak_live);
        while (idle > bound) {
          std::deque<IdleBlock>* oldest = nullptr;
          for (auto& q : free_blocks) {
            if (!q.empty() && (oldest == nullptr || q.front().freed_at < oldest->front().freed_at)) oldest = &q;
          }
          evicted.push_back(oldest->front().block);
          idle -= header(oldest->front().block).bytes;
          oldest->pop_front();
        }
      }
      for (char* e : evicted) dispose(e, kHeader + header(e).bytes);
    }
  };

  static Header& header(char* block) { return *reinterpret_cast<Header*>(block); }

  static void* obtain(size_t total) {
    if (total >= kMapFrom) {
      void* p = ::mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      return p == MAP_FAILED ? nullptr : p;
    }
    void* p = nullptr;
    return posix_memalign(&p, kHeader, total) == 0 ? p : nullptr;
  }
  static void dispose(char* block, size_t total) {
    if (total >= kMapFrom) {
      ::munmap(block, total);
    } else {
      std::free(block);
    }
  }

  static Pool& pool() {
    static Pool* p = new Pool;  // never destroyed: tensors may be freed during static destruction
    return *p;
  }
  static void release(void* data) {
    if (data != nullptr) pool().give_back(data);
  }
};

}  // namespace

void pool_tensor_memory() {
  static std::once_flag once;
  std::call_once(once, [] {
    static PooledCpuAllocator allocator;
    c10::SetCPUAllocator(&allocator, /*priority=*/1);
  });
}

TensorPoolStats tensor_pool_stats() { return PooledCpuAllocator::stats(); }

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

QuietBetaNotices& quiet_handler() {
  static QuietBetaNotices handler;
  return handler;
}

}  // namespace

void quiet_known_warnings() {
  static std::once_flag once;
  std::call_once(once, [] { c10::Warning::set_warning_handler(&quiet_handler()); });
}

void use_one_torch_thread_here() {
  omp_set_num_threads(1);
  c10::Warning::set_warning_handler(&quiet_handler());
}

void set_torch_threads(int n) {
  keep_freed_memory();
#if !defined(__SANITIZE_ADDRESS__)  // ASan must see every tensor freed to find a use after it
  pool_tensor_memory();
#endif
  quiet_known_warnings();
  torch::set_num_threads(n > 0 ? n : num_cores());
}

}  // namespace relnav
