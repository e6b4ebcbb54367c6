#include "sim/base/system_memory.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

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

}  // namespace relnav
