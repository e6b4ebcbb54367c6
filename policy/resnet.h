// Small ResNet image encoder: strided 3x3 stem + max-pool, stages of basic
// residual blocks (each stage starts with stride 2 and a 1x1 projection),
// average pool onto a fixed grid, flatten, linear, ReLU. The grid keeps
// *where* things are: a global average would make "circle on the left" and
// "circle on the right" the same feature, and the task is exactly that choice.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace relnav {

struct ResNetConfig {
  int in_channels = 3;
  // Sized for 2 cores (docs/training.md, "The RGB encoder"); resnet_flops gives the cost.
  std::vector<int> widths = {32, 64, 128};
  int blocks_per_stage = 2;
  int pool_grid = 4;  // final map average-pooled to pool_grid x pool_grid; 1 = global
  int out_dim = 128;
  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// Multiply-adds of one forward pass on an h x w image: convolutions, the 1x1
// projections and the final linear. Norms, ReLUs, pools and adds are left out
// (they are O(activations), not O(weights x activations)).
int64_t resnet_flops(const ResNetConfig& cfg, int h, int w);

// torch::max_pool2d(x, 3, 2, 1) on [B, C, H, W], bitwise the same outputs and
// gradients, computed in the channels-last layout, where LibTorch 1.13's CPU
// kernels are vectorised (its contiguous forward is not).
torch::Tensor max_pool_3x3_stride2(const torch::Tensor& x);

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int in_channels, int out_channels, int stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, proj_{nullptr};
  torch::nn::GroupNorm norm1_{nullptr}, norm2_{nullptr}, proj_norm_{nullptr};
};
TORCH_MODULE(BasicBlock);

class ResNetEncoderImpl : public torch::nn::Module {
 public:
  explicit ResNetEncoderImpl(const ResNetConfig& cfg = {});
  // x: [B, in_channels, H, W] float in [0, 1] -> [B, out_dim].
  torch::Tensor forward(const torch::Tensor& x);
  const ResNetConfig& config() const { return cfg_; }

 private:
  ResNetConfig cfg_;
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::GroupNorm stem_norm_{nullptr};
  torch::nn::Sequential stages_{nullptr};
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(ResNetEncoder);

}  // namespace relnav
