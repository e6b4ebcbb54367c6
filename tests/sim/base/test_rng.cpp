#include "sim/base/rng.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace relnav {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs |= x != c.next_u64();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, UniformIntStaysInRangeAndHitsEnds) {
  Rng r(1);
  bool lo = false, hi = false;
  for (int i = 0; i < 10000; ++i) {
    const int64_t v = r.uniform_int(-3, 4);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 4);
    lo |= v == -3;
    hi |= v == 4;
  }
  EXPECT_TRUE(lo && hi);
  EXPECT_EQ(r.uniform_int(5, 5), 5);
}

TEST(Rng, UniformIntPassesChiSquare) {
  Rng r(7);
  constexpr int kBins = 10, kDraws = 100000;
  std::vector<int> count(kBins);
  for (int i = 0; i < kDraws; ++i) ++count[static_cast<size_t>(r.uniform_int(0, kBins - 1))];
  double chi2 = 0;
  const double expect = static_cast<double>(kDraws) / kBins;
  for (int c : count) chi2 += (c - expect) * (c - expect) / expect;
  EXPECT_LT(chi2, 27.88);  // p = 0.001 for 9 degrees of freedom
}

TEST(Rng, UniformRealInHalfOpenUnitInterval) {
  Rng r(3);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
}

TEST(Rng, DerivedStreamsAreDistinct) {
  std::set<uint64_t> seen;
  for (uint64_t s = 0; s < 4; ++s)
    for (uint64_t k = 0; k < 256; ++k) seen.insert(derive_seed(s, k));
  EXPECT_EQ(seen.size(), 4u * 256u);
}

}  // namespace
}  // namespace relnav
