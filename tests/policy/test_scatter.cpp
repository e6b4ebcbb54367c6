#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "policy/scatter.h"

namespace relnav {
namespace {

torch::Tensor idx(std::vector<int64_t> v) { return torch::tensor(v, torch::kInt64); }

// Softmax of one group computed in long double from the definition.
std::vector<double> reference_softmax(const std::vector<double>& x) {
  long double m = x[0];
  for (double v : x) m = std::max<long double>(m, v);
  long double s = 0;
  for (double v : x) s += std::exp(static_cast<long double>(v) - m);
  std::vector<double> out;
  for (double v : x)
    out.push_back(static_cast<double>(std::exp(static_cast<long double>(v) - m) / s));
  return out;
}

TEST(Scatter, SumMeanMaxPerGroupAndZeroForEmptyGroups) {
  // Groups: 0 <- {1, 4}, 1 <- {} , 2 <- {-3, -5, 2}, 3 <- {-7}
  const torch::Tensor src = torch::tensor({1.f, -3.f, 4.f, -5.f, 2.f, -7.f});
  const torch::Tensor index = idx({0, 2, 0, 2, 2, 3});
  EXPECT_TRUE(torch::equal(scatter_sum(src, index, 4), torch::tensor({5.f, 0.f, -6.f, -7.f})));
  EXPECT_TRUE(torch::allclose(scatter_mean(src, index, 4), torch::tensor({2.5f, 0.f, -2.f, -7.f})));
  // A negative max must not be replaced by the 0 the output starts from.
  EXPECT_TRUE(torch::equal(scatter_max(src, index, 4), torch::tensor({4.f, 0.f, 2.f, -7.f})));
  EXPECT_TRUE(torch::equal(scatter_max(src.neg(), index, 4), torch::tensor({-1.f, 0.f, 5.f, 7.f})));
  EXPECT_TRUE(
      torch::equal(scatter_count(index, 4, src.options()), torch::tensor({2.f, 0.f, 3.f, 1.f})));
}

TEST(Scatter, WorksOnTrailingColumns) {
  const torch::Tensor src = torch::arange(12, torch::kFloat32).view({6, 2});
  const torch::Tensor index = idx({1, 0, 1, 0, 2, 2});
  const torch::Tensor s = scatter_sum(src, index, 3);
  EXPECT_TRUE(torch::equal(
      s, torch::tensor({2.f + 6, 3.f + 7, 0.f + 4, 1.f + 5, 8.f + 10, 9.f + 11}).view({3, 2})));
  const torch::Tensor m = scatter_max(src, index, 3);
  EXPECT_TRUE(torch::equal(m, torch::tensor({6.f, 7.f, 4.f, 5.f, 10.f, 11.f}).view({3, 2})));
  const torch::Tensor sm = scatter_softmax(src, index, 3);
  EXPECT_TRUE(torch::allclose(scatter_sum(sm, index, 3), torch::ones({3, 2})));
}

TEST(Scatter, SoftmaxMatchesDefinitionPerGroup) {
  const std::vector<double> vals = {0.3, -1.2, 2.0, 0.7, -0.1, 5.0, 1.5};
  const std::vector<int64_t> groups = {0, 1, 0, 0, 1, 2, 1};
  const torch::Tensor out = scatter_softmax(torch::tensor(vals, torch::kFloat64), idx(groups), 3);
  for (int64_t g = 0; g < 3; ++g) {
    std::vector<double> x;
    std::vector<size_t> rows;
    for (size_t i = 0; i < vals.size(); ++i)
      if (groups[i] == g) {
        x.push_back(vals[i]);
        rows.push_back(i);
      }
    const std::vector<double> ref = reference_softmax(x);
    for (size_t j = 0; j < rows.size(); ++j)
      EXPECT_NEAR(out[static_cast<int64_t>(rows[j])].item<double>(), ref[j], 1e-12);
  }
}

TEST(Scatter, SoftmaxStableWithHugeLogits) {
  // A plain exp overflows float at ~88; these would give inf / inf = NaN.
  const std::vector<double> vals = {1e4, 1e4 - 1, 1e4 - 2, -1e4, -1e4 + 3, 1e4, -1e4};
  const std::vector<int64_t> groups = {0, 0, 0, 1, 1, 2, 0};
  const torch::Tensor out = scatter_softmax(torch::tensor(vals, torch::kFloat32), idx(groups), 4);
  ASSERT_TRUE(torch::isfinite(out).all().item<bool>());
  const std::vector<double> g0 = reference_softmax({1e4, 1e4 - 1, 1e4 - 2, -1e4});
  const std::vector<double> g1 = reference_softmax({-1e4, -1e4 + 3});
  EXPECT_NEAR(out[0].item<float>(), g0[0], 1e-6);
  EXPECT_NEAR(out[1].item<float>(), g0[1], 1e-6);
  EXPECT_NEAR(out[2].item<float>(), g0[2], 1e-6);
  EXPECT_EQ(out[6].item<float>(), 0.f);
  EXPECT_NEAR(out[3].item<float>(), g1[0], 1e-6);
  EXPECT_NEAR(out[4].item<float>(), g1[1], 1e-6);
  EXPECT_FLOAT_EQ(out[5].item<float>(), 1.f);
  // The gradient is finite as well.
  torch::Tensor x = torch::tensor(vals, torch::kFloat32).requires_grad_(true);
  (scatter_softmax(x, idx(groups), 4) * torch::arange(7, torch::kFloat32)).sum().backward();
  EXPECT_TRUE(torch::isfinite(x.grad()).all().item<bool>());
}

TEST(Scatter, SoftmaxGradientMatchesFiniteDifferences) {
  torch::manual_seed(3);
  const torch::Tensor index = idx({0, 1, 0, 2, 1, 0});
  const torch::Tensor w = torch::randn({6, 2}, torch::kFloat64);
  torch::Tensor x = torch::randn({6, 2}, torch::kFloat64).requires_grad_(true);
  auto loss = [&] { return (scatter_softmax(x, index, 3) * w).sum(); };
  loss().backward();
  const torch::Tensor analytic = x.grad().clone();
  torch::NoGradGuard no_grad;
  const double eps = 1e-6;
  for (int64_t i = 0; i < 6; ++i)
    for (int64_t j = 0; j < 2; ++j) {
      const double orig = x[i][j].item<double>();
      x[i][j].fill_(orig + eps);
      const double up = loss().item<double>();
      x[i][j].fill_(orig - eps);
      const double down = loss().item<double>();
      x[i][j].fill_(orig);
      EXPECT_NEAR(analytic[i][j].item<double>(), (up - down) / (2 * eps), 1e-8);
    }
  // Group 2 has one row: its softmax is constant 1, so its gradient is 0.
  EXPECT_EQ(analytic[3][0].item<double>(), 0.0);
  EXPECT_GT(analytic.abs().sum().item<double>(), 1e-3);
}

TEST(Scatter, RejectsMismatchedIndex) {
  EXPECT_THROW(scatter_sum(torch::ones({3}), idx({0, 1}), 2), std::invalid_argument);
  EXPECT_THROW(scatter_softmax(torch::ones({2}), torch::zeros({2}, torch::kInt32), 2),
               std::invalid_argument);
}

}  // namespace
}  // namespace relnav
