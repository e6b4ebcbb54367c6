// Integers from environment variables (torchrun's RANK, MASTER_PORT, ...),
// refused in one line when they are not whole numbers in range.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace relnav {

// `fallback` when `name` is unset; std::invalid_argument naming the variable
// and its value when it is not an integer in [lo, hi].
inline long long env_int(const char* name, long long fallback, long long lo, long long hi) {
  const char* v = std::getenv(name);
  if (v == nullptr) return fallback;
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(v, &end, 10);
  if (*v == '\0' || *end != '\0' || errno != 0 || x < lo || x > hi)
    throw std::invalid_argument("environment variable " + std::string(name) + "='" + v + "' is not an integer in " +
                                std::to_string(lo) + ".." + std::to_string(hi));
  return x;
}

}  // namespace relnav
