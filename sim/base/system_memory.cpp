#include "sim/base/system_memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace relnav {

namespace {

uint64_t mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  return 0;
}

// memory.max - memory.current of the cgroup this process is in; 0 when unlimited or unknown.
uint64_t cgroup_left() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(self, line))
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  if (path.empty()) return 0;
  const std::string dir = "/sys/fs/cgroup" + path;
  std::ifstream max_in(dir + "/memory.max"), cur_in(dir + "/memory.current");
  std::string max_text;
  uint64_t current = 0, max = 0;
  if (!(max_in >> max_text) || max_text == "max" || !(cur_in >> current)) return 0;
  std::istringstream(max_text) >> max;
  return max > current ? max - current : 1;
}

}  // namespace

uint64_t available_memory_bytes() {
  const uint64_t avail = mem_available(), left = cgroup_left();
  if (avail == 0) return left;
  return left == 0 ? avail : std::min(avail, left);
}

std::string gib_text(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", bytes / (1024.0 * 1024 * 1024));
  return buf;
}

void check_memory_fits(double need_bytes, const std::string& claim, const std::string& detail,
                       const std::string& advice) {
  const uint64_t available = available_memory_bytes();
  if (available == 0 || need_bytes <= static_cast<double>(available)) return;
  throw std::invalid_argument(claim + " about " + gib_text(need_bytes) + " GiB" + detail + ", more than the " +
                              gib_text(static_cast<double>(available)) + " GiB this machine has available" + advice);
}

}  // namespace relnav
