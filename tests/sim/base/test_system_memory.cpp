#include "sim/base/system_memory.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace relnav {
namespace {

TEST(SystemMemory, TheMemoryLeftIsKnownHereAndBelowTheMachinesTotal) {
  const uint64_t left = available_memory_bytes();
  ASSERT_GT(left, 0u);  // Linux with /proc: known
  EXPECT_LT(left, uint64_t{1} << 50);
}

TEST(SystemMemory, WhatFitsPassesAndWhatDoesNotIsOneLineNamingBothSizes) {
  EXPECT_NO_THROW(check_memory_fits(1024.0, "a byte count needs"));
  const double need = 1e15;  // about 931,323 GiB
  try {
    check_memory_fits(need, "this test needs", " (all of it)", "; ask for less");
    FAIL() << "1e15 bytes fit";
  } catch (const std::invalid_argument& e) {
    const std::string line = e.what();
    EXPECT_EQ(line.rfind("this test needs about 931322.6 GiB (all of it), more than the ", 0), 0u) << line;
    EXPECT_NE(line.find(" GiB this machine has available; ask for less"), std::string::npos) << line;
    EXPECT_EQ(line.find('\n'), std::string::npos);
  }
  EXPECT_EQ(gib_text(1.5 * 1024 * 1024 * 1024), "1.5");
}

}  // namespace
}  // namespace relnav
