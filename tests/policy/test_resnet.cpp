#include <gtest/gtest.h>

#include <iostream>

#include "policy/resnet.h"

namespace relnav {
namespace {

TEST(ResNet, DefaultCostsFiftyToHundredMegaMacsAt128) {
  const int64_t macs = resnet_flops(ResNetConfig{}, 128, 128);
  std::cout << "default ResNetEncoder at 128x128: " << macs / 1e6 << " M multiply-adds\n";
  EXPECT_GE(macs, 50'000'000);
  EXPECT_LE(macs, 100'000'000);
}

TEST(ResNet, FlopsMatchHandCountOfTinyNet) {
  ResNetConfig c;
  c.in_channels = 1;
  c.widths = {2};
  c.blocks_per_stage = 1;
  c.out_dim = 3;
  // 8x8 -> stem 3x3/2: 4x4x2, 16*2*1*9 = 288; pool -> 2x2; block /2 -> 1x1:
  // conv1 2*2*9 = 36, conv2 36, projection 2*2 = 4; linear 2*3 = 6.
  EXPECT_EQ(resnet_flops(c, 8, 8), 288 + 36 + 36 + 4 + 6);
  c.blocks_per_stage = 2;  // one more block of two 2->2 3x3 convs at 1x1
  EXPECT_EQ(resnet_flops(c, 8, 8), 288 + 36 + 36 + 4 + 6 + 72);
}

TEST(ResNet, OutputShapeAndRange) {
  torch::manual_seed(0);
  ResNetEncoder enc;
  const torch::Tensor y = enc(torch::rand({2, 3, 128, 128}));
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 128}));
  EXPECT_GE(y.min().item<float>(), 0.f);  // final ReLU
  EXPECT_GT(y.max().item<float>(), 0.f);
  ResNetConfig depth;
  depth.in_channels = 1;
  depth.out_dim = 32;
  ResNetEncoder denc(depth);
  EXPECT_EQ(denc(torch::rand({3, 1, 64, 48})).sizes(), (std::vector<int64_t>{3, 32}));
}

TEST(ResNet, SamplesAreIndependentOfBatchAndMode) {
  // GroupNorm keeps each sample's features a function of that sample alone,
  // in train and eval mode alike (BatchNorm would fail both checks).
  torch::manual_seed(1);
  ResNetEncoder enc;
  const torch::Tensor x = torch::rand({4, 3, 64, 64});
  enc->train();
  const torch::Tensor batched = enc(x);
  const torch::Tensor single = enc(x.slice(0, 2, 3));
  EXPECT_TRUE(torch::allclose(batched.slice(0, 2, 3), single, 1e-5, 1e-5));
  enc->eval();
  EXPECT_TRUE(torch::allclose(enc(x), batched, 1e-5, 1e-5));
  EXPECT_FALSE(torch::allclose(batched[0], batched[1]));  // not a constant function
}

TEST(ResNet, GradientsReachTheStem) {
  torch::manual_seed(2);
  ResNetEncoder enc;
  enc(torch::rand({2, 3, 64, 64})).sum().backward();
  for (const auto& p : enc->named_parameters()) {
    if (p.key() == "stem.weight") {
      ASSERT_TRUE(p.value().grad().defined());
      EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.f);
      return;
    }
  }
  FAIL() << "no stem.weight parameter";
}

TEST(ResNet, RejectsBadInputAndConfig) {
  ResNetEncoder enc;
  EXPECT_THROW(enc(torch::rand({1, 1, 32, 32})), std::invalid_argument);
  EXPECT_THROW(enc(torch::rand({3, 32, 32})), std::invalid_argument);
  ResNetConfig bad;
  bad.widths = {};
  EXPECT_THROW(ResNetEncoder{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace relnav
