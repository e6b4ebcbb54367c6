#include "policy/ppo.h"

#include <gtest/gtest.h>

#include <cmath>

namespace relnav {
namespace {

torch::Tensor t2(std::vector<float> v, int64_t T, int64_t N) { return torch::tensor(v).view({T, N}); }

TEST(Gae, MatchesHandComputedValues) {
  // One env, three steps, the episode ends at step 1.
  const auto r = t2({1.f, 0.f, 2.f}, 3, 1), v = t2({0.5f, 0.2f, 1.f}, 3, 1);
  const auto d = t2({0.f, 1.f, 0.f}, 3, 1);
  const auto next_v = torch::tensor({3.f});
  const double g = 0.9, l = 0.8;
  const auto adv = compute_gae(r, v, d, next_v, g, l);
  const double d2 = 2 + g * 3 - 1.0;          // step 2 bootstraps from next_value
  const double a2 = d2;
  const double d1 = 0 + 0 - 0.2;              // terminal: no bootstrap, no carry
  const double a1 = d1;
  const double d0 = 1 + g * 0.2 - 0.5;
  const double a0 = d0 + g * l * a1;
  EXPECT_NEAR(adv[0][0].item<double>(), a0, 1e-6);
  EXPECT_NEAR(adv[1][0].item<double>(), a1, 1e-6);
  EXPECT_NEAR(adv[2][0].item<double>(), a2, 1e-6);
}

TEST(Gae, OneStepEpisodesReduceToTheBandit) {
  const auto r = t2({1, 0, 1, 1, 0, 0}, 3, 2), v = t2({0.3f, 0.6f, 0.1f, 0.9f, 0.5f, 0.4f}, 3, 2);
  const auto d = torch::ones({3, 2});
  const auto adv = compute_gae(r, v, d, torch::tensor({7.f, -7.f}), 0.99, 0.95);
  EXPECT_TRUE(torch::allclose(adv, r - v));
}

TEST(PpoLoss, MatchesHandComputedValues) {
  PpoHyper h;
  h.norm_adv = false;
  h.clip_coef = 0.2;
  h.ent_coef = 0.01;
  h.vf_coef = 0.5;
  const auto old_lp = torch::tensor({std::log(0.5f), std::log(0.5f)});
  const auto new_lp = torch::tensor({std::log(0.8f), std::log(0.3f)});  // ratios 1.6, 0.6
  const auto adv = torch::tensor({1.f, -2.f});
  const auto new_v = torch::tensor({0.9f, 0.0f}), old_v = torch::tensor({0.5f, 0.5f});
  const auto ret = torch::tensor({1.f, 0.f});
  const auto ent = torch::tensor({0.5f, 0.7f});
  const PpoLoss l = ppo_loss(new_lp, old_lp, adv, new_v, old_v, ret, ent, h);
  // pg: max(-A r, -A clip(r)): sample 0: max(-1.6, -1.2) = -1.2; sample 1: max(1.2, 1.6) = 1.6
  EXPECT_NEAR(l.pg_loss.item<double>(), (-1.2 + 1.6) / 2, 1e-6);
  // v: sample 0: unclipped (0.9-1)^2 = 0.01, clipped 0.5+0.2=0.7 -> 0.09; max 0.09
  //    sample 1: unclipped 0, clipped 0.5-0.2=0.3 -> 0.09; max 0.09
  EXPECT_NEAR(l.v_loss.item<double>(), 0.5 * 0.09, 1e-6);
  EXPECT_NEAR(l.entropy.item<double>(), 0.6, 1e-6);
  EXPECT_NEAR(l.loss.item<double>(), 0.2 - 0.01 * 0.6 + 0.5 * 0.045, 1e-6);
  EXPECT_NEAR(l.clipfrac.item<double>(), 1.0, 1e-6);
  const double kl = ((1.6 - 1) - std::log(1.6) + (0.6 - 1) - std::log(0.6)) / 2;
  EXPECT_NEAR(l.approx_kl.item<double>(), kl, 1e-5);
}

TEST(PpoLoss, NormalisesAdvantagesWithUnbiasedStd) {
  PpoHyper h;
  h.clip_coef = 10;  // no clipping: pg_loss = -mean(norm_adv * ratio)
  const auto lp = torch::zeros({3});
  const auto adv = torch::tensor({1.f, 2.f, 6.f});
  const auto z = torch::zeros({3});
  const PpoLoss l = ppo_loss(lp, lp, adv, z, z, z, z, h);
  // ratio 1 everywhere: mean of normalised advantages is 0.
  EXPECT_NEAR(l.pg_loss.item<double>(), 0.0, 1e-6);
  const auto new_lp = torch::tensor({0.f, 0.f, std::log(2.f)});
  const PpoLoss l2 = ppo_loss(new_lp, lp, adv, z, z, z, z, h);
  const double mean = 3, sd = std::sqrt(((1 - 3.) * (1 - 3.) + 1 + 9) / 2.0);  // Bessel
  const double n0 = (1 - mean) / sd, n1 = (2 - mean) / sd, n2 = (6 - mean) / sd;
  EXPECT_NEAR(l2.pg_loss.item<double>(), -(n0 + n1 + 2 * n2) / 3, 1e-5);
}

TEST(PpoLoss, ClippedGradientVanishesOutsideTheTrustRegion) {
  PpoHyper h;
  h.norm_adv = false;
  auto new_lp = torch::tensor({std::log(2.f)}).requires_grad_();  // ratio 2 > 1.2
  const auto old_lp = torch::zeros({1});
  const auto z = torch::zeros({1});
  ppo_loss(new_lp, old_lp, torch::ones({1}), z, z, z, z, h).pg_loss.backward();
  EXPECT_EQ(new_lp.grad().item<float>(), 0.f);
}

}  // namespace
}  // namespace relnav
