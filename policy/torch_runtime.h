// Process-wide settings LibTorch needs to run fast on CPU.
#pragma once

#include <cstddef>
#include <cstdint>

namespace relnav {

// Sets LibTorch's intra-op threads (n > 0 as given, 0 = every core) and, once
// per process, keeps freed memory in the heap (keep_freed_memory), pools
// tensor memory (pool_tensor_memory) and quiets LibTorch's notices that carry
// no news (quiet_known_warnings).
void set_torch_threads(int n);

// For a thread of our own that runs LibTorch ops beside others (training's
// shards): one OpenMP thread, since OpenMP keeps its thread count per thread
// and oneDNN's convolutions read it, and the notices quieted as on the main
// thread (LibTorch keeps its warning handler per thread too).
void use_one_torch_thread_here();

// Drops LibTorch's "scatter_reduce() is in beta" notice; other warnings print.
void quiet_known_warnings();

// glibc serves every allocation above its mmap threshold (at most 32 MiB) with
// a fresh mmap and unmaps it on free, so each training step page-faults its
// activations in again. In a VM a page fault is slow: at batch 128 the CNN
// spent most of its time there (bench/results/README.md, "CPU runtime").
// Taking big blocks from the heap and never trimming it makes
// memory reused instead; the cost is that the process keeps its peak size.
void keep_freed_memory();

// Makes LibTorch's CPU tensors come from a pool of freed blocks kept by size
// class, so memory levels off near the working set however tensor sizes vary
// (once per process; set_torch_threads does it). Tensors allocated before it
// keep their own deleter.
void pool_tensor_memory();

struct TensorPoolStats {
  size_t live_bytes = 0;       // in tensors now, rounded up to their classes
  size_t idle_bytes = 0;       // kept for reuse
  size_t peak_live_bytes = 0;
  uint64_t blocks_obtained = 0;  // from malloc or mmap, over the process
};
TensorPoolStats tensor_pool_stats();

}  // namespace relnav
