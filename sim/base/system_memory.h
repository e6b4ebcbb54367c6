// How much memory this process may still take: what settings are checked
// against before a run starts.
#pragma once

#include <cstdint>
#include <string>

namespace relnav {

// The kernel's MemAvailable, or less where this process's cgroup (v2) has a
// lower limit left; 0 when neither can be read.
uint64_t available_memory_bytes();

// Refuses (std::invalid_argument, one line) what needs more than that:
// "<claim> about X GiB<detail>, more than the Y GiB this machine has
// available<advice>". Nothing is refused when the memory left is unknown.
void check_memory_fits(double need_bytes, const std::string& claim, const std::string& detail = "",
                       const std::string& advice = "");

// Bytes as GiB with one decimal, as the line above writes them.
std::string gib_text(double bytes);

}  // namespace relnav
