// How much memory this process may still take: what settings are checked
// against before a run starts.
#pragma once

#include <cstdint>

namespace relnav {

// The kernel's MemAvailable, or less where this process's cgroup (v2) has a
// lower limit left; 0 when neither can be read.
uint64_t available_memory_bytes();

}  // namespace relnav
