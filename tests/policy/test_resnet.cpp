#include <gtest/gtest.h>

#include <iostream>

#include "policy/resnet.h"

namespace relnav {
namespace {

TEST(ResNet, DefaultCostsFiftyToHundredMegaFlopsAt128) {
  const int64_t macs = resnet_flops(ResNetConfig{}, 128, 128);
  std::cout << "default ResNetEncoder at 128x128: " << macs / 1e6 << " M multiply-adds\n";
  EXPECT_GE(2 * macs, 50'000'000);  // a multiply-add is two FLOPs
  EXPECT_LE(2 * macs, 100'000'000);
}

TEST(ResNet, FlopsMatchHandCountOfTinyNet) {
  ResNetConfig c;
  c.in_channels = 1;
  c.widths = {2};
  c.blocks_per_stage = 1;
  c.pool_grid = 1;
  c.out_dim = 3;
  // 8x8 -> stem 3x3/2: 4x4x2, 16*2*1*9 = 288; pool -> 2x2; block /2 -> 1x1:
  // conv1 2*2*9 = 36, conv2 36, projection 2*2 = 4; linear 2*3 = 6.
  EXPECT_EQ(resnet_flops(c, 8, 8), 288 + 36 + 36 + 4 + 6);
  c.blocks_per_stage = 2;  // one more block of two 2->2 3x3 convs at 1x1
  EXPECT_EQ(resnet_flops(c, 8, 8), 288 + 36 + 36 + 4 + 6 + 72);
  c.pool_grid = 2;  // the linear sees 2 channels x 4 cells
  EXPECT_EQ(resnet_flops(c, 8, 8), 288 + 36 + 36 + 4 + 2 * 4 * 3 + 72);
}

// The same square shifted by a multiple of the total stride (32 px): convs and
// GroupNorm are shift-equivariant there, so a global average cannot tell the
// two apart, while the pooling grid must.
TEST(ResNet, GridPoolingKeepsLeftFromRight) {
  auto features = [](int grid) {
    torch::manual_seed(3);
    ResNetConfig c;
    c.pool_grid = grid;
    ResNetEncoder enc(c);
    enc->eval();
    torch::NoGradGuard ng;
    torch::Tensor x = torch::zeros({2, 3, 128, 128});
    x.index_put_({0, torch::indexing::Slice(), torch::indexing::Slice(56, 72), torch::indexing::Slice(24, 40)}, 1.f);
    x.index_put_({1, torch::indexing::Slice(), torch::indexing::Slice(56, 72), torch::indexing::Slice(88, 104)}, 1.f);
    const torch::Tensor y = enc(x);
    return ((y[0] - y[1]).norm() / (y[0].norm() + y[1].norm())).item<float>();
  };
  EXPECT_LT(features(1), 0.02f);  // the global average: left and right look alike
  EXPECT_GT(features(4), 0.1f);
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

TEST(ResNet, ChannelsLastMaxPoolIsBitwiseLibTorchsForwardAndBackward) {
  torch::manual_seed(3);
  for (const std::vector<int64_t>& shape :
       std::vector<std::vector<int64_t>>{{1, 16, 32, 32}, {3, 8, 31, 31}, {33, 16, 16, 16}, {2, 4, 7, 5}}) {
    // Rounded ReLU outputs: many equal values in a window, so the index a tie
    // picks (where the gradient goes) is tested too.
    const torch::Tensor base = torch::relu(torch::randn(shape) * 2).round();
    const torch::Tensor a = base.clone().requires_grad_(true);
    const torch::Tensor b = base.clone().requires_grad_(true);
    const torch::Tensor ya = torch::max_pool2d(a, 3, 2, 1);
    const torch::Tensor yb = max_pool_3x3_stride2(b);
    const torch::Tensor g = torch::randn(ya.sizes());
    ya.backward(g);
    yb.backward(g);
    EXPECT_TRUE(torch::equal(ya, yb));
    EXPECT_TRUE(yb.is_contiguous());
    EXPECT_TRUE(torch::equal(a.grad(), b.grad()));
    EXPECT_TRUE(b.grad().is_contiguous());
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::equal(max_pool_3x3_stride2(base), ya));
  }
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
