// Process-wide settings LibTorch needs to run fast on CPU.
#pragma once

namespace relnav {

// Sets LibTorch's intra-op threads (n > 0 as given, 0 = every core) and, once
// per process, keeps freed memory in the heap (keep_freed_memory) and
// quiets LibTorch's notices that carry no news (quiet_known_warnings).
void set_torch_threads(int n);

// Drops LibTorch's "scatter_reduce() is in beta" notice; other warnings print.
void quiet_known_warnings();

// glibc serves every allocation above its mmap threshold (at most 32 MiB) with
// a fresh mmap and unmaps it on free, so each training step page-faults its
// activations in again. In a VM a page fault is slow: at batch 128 the CNN
// spent most of its time there (5.7 M minor faults in a 90 s run, and 10x fewer
// with this). Taking big blocks from the heap and never trimming it makes
// memory reused instead; the cost is that the process keeps its peak size.
void keep_freed_memory();

}  // namespace relnav
