#include "policy/resnet.h"

#include <stdexcept>
#include <string>

namespace relnav {

namespace {

// Output size of a convolution or pool along one axis.
int conv_out(int n, int kernel, int stride, int pad) { return (n + 2 * pad - kernel) / stride + 1; }

constexpr int kStemKernel = 3;

// GroupNorm rather than BatchNorm: statistics are per sample, so train and
// eval modes compute the same function and a PPO minibatch's composition (or
// size 1 at rollout time) cannot change a sample's features.
torch::nn::GroupNorm group_norm(int channels) {
  int groups = 8;
  while (channels % groups != 0) groups /= 2;
  return torch::nn::GroupNorm(torch::nn::GroupNormOptions(groups, channels));
}

torch::nn::Conv2d conv(int in, int out, int kernel, int stride) {
  // No bias: every conv is followed by a norm that has its own shift.
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false));
}

// The stem's pool in channels-last: the layout changes, the arithmetic does
// not (a max, and a backward that sums each input's gradient over output
// positions in the same raster order).
struct ChannelsLastMaxPool : torch::autograd::Function<ChannelsLastMaxPool> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x) {
    const torch::Tensor xcl = x.contiguous(c10::MemoryFormat::ChannelsLast);
    auto [y, indices] = at::max_pool2d_with_indices(xcl, {3, 3}, {2, 2}, {1, 1});
    ctx->save_for_backward({xcl, indices});
    return y.contiguous();
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor g = grad[0].contiguous(c10::MemoryFormat::ChannelsLast);
    return {at::max_pool2d_with_indices_backward(g, saved[0], {3, 3}, {2, 2}, {1, 1}, {1, 1},
                                                 /*ceil_mode=*/false, saved[1])
                .contiguous()};
  }
};

}  // namespace

torch::Tensor max_pool_3x3_stride2(const torch::Tensor& x) {
  if (!(torch::GradMode::is_enabled() && x.requires_grad()))
    return torch::max_pool2d(x.contiguous(c10::MemoryFormat::ChannelsLast), 3, 2, 1).contiguous();
  return ChannelsLastMaxPool::apply(x);
}

void ResNetConfig::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("ResNetConfig: " + m); };
  if (in_channels < 1 || in_channels > 16) fail("in_channels must be 1..16");
  if (widths.empty() || widths.size() > 6) fail("widths must list 1..6 stage widths");
  for (int w : widths)
    if (w < 1 || w > 512) fail("widths must be 1..512");
  if (blocks_per_stage < 1 || blocks_per_stage > 8) fail("blocks_per_stage must be 1..8");
  if (pool_grid < 1 || pool_grid > 16) fail("pool_grid must be 1..16");
  if (out_dim < 1 || out_dim > 4096) fail("out_dim must be 1..4096");
  // The final linear layer, pool_grid^2 * width -> out_dim, is the one that can grow without bound.
  const int64_t head = int64_t{pool_grid} * pool_grid * widths.back() * out_dim;
  if (head > 16'000'000)
    fail("pool_grid^2 x last width x out_dim = " + std::to_string(head) +
         " weights in the final linear layer, over 16,000,000 (lower cnn_pool_grid or cnn_out)");
}

int64_t resnet_flops(const ResNetConfig& cfg, int h, int w) {
  cfg.validate();
  auto conv_macs = [](int64_t oh, int64_t ow, int64_t cin, int64_t cout, int64_t k) {
    return oh * ow * cout * cin * k * k;
  };
  const int pad = kStemKernel / 2;
  h = conv_out(h, kStemKernel, 2, pad);
  w = conv_out(w, kStemKernel, 2, pad);
  int c = cfg.widths.front();
  int64_t macs = conv_macs(h, w, cfg.in_channels, c, kStemKernel);
  h = conv_out(h, 3, 2, 1);  // max-pool
  w = conv_out(w, 3, 2, 1);
  for (int width : cfg.widths) {
    h = conv_out(h, 3, 2, 1);
    w = conv_out(w, 3, 2, 1);
    macs += conv_macs(h, w, c, width, 3) + conv_macs(h, w, width, width, 3) +
            conv_macs(h, w, c, width, 1);
    macs += static_cast<int64_t>(cfg.blocks_per_stage - 1) * 2 * conv_macs(h, w, width, width, 3);
    c = width;
  }
  return macs + static_cast<int64_t>(c) * cfg.pool_grid * cfg.pool_grid * cfg.out_dim;
}

BasicBlockImpl::BasicBlockImpl(int in_channels, int out_channels, int stride) {
  conv1_ = register_module("conv1", conv(in_channels, out_channels, 3, stride));
  norm1_ = register_module("norm1", group_norm(out_channels));
  conv2_ = register_module("conv2", conv(out_channels, out_channels, 3, 1));
  norm2_ = register_module("norm2", group_norm(out_channels));
  // Zero-init the last scale so each block starts as (nearly) the identity:
  // deep residual stacks then train from the first update.
  torch::nn::init::zeros_(norm2_->weight);
  if (stride != 1 || in_channels != out_channels) {
    proj_ = register_module("proj", conv(in_channels, out_channels, 1, stride));
    proj_norm_ = register_module("proj_norm", group_norm(out_channels));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(norm1_(conv1_(x)));
  y = norm2_(conv2_(y));
  const torch::Tensor shortcut = proj_ ? proj_norm_(proj_(x)) : x;
  return torch::relu(y + shortcut);
}

ResNetEncoderImpl::ResNetEncoderImpl(const ResNetConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  stem_ = register_module("stem", conv(cfg_.in_channels, cfg_.widths.front(), kStemKernel, 2));
  stem_norm_ = register_module("stem_norm", group_norm(cfg_.widths.front()));
  stages_ = torch::nn::Sequential();
  int c = cfg_.widths.front();
  for (int width : cfg_.widths) {
    for (int b = 0; b < cfg_.blocks_per_stage; ++b) {
      stages_->push_back(BasicBlock(c, width, b == 0 ? 2 : 1));
      c = width;
    }
  }
  stages_ = register_module("stages", stages_);
  fc_ = register_module("fc", torch::nn::Linear(c * cfg_.pool_grid * cfg_.pool_grid, cfg_.out_dim));
}

torch::Tensor ResNetEncoderImpl::forward(const torch::Tensor& x) {
  if (x.dim() != 4 || x.size(1) != cfg_.in_channels)
    throw std::invalid_argument(
        "ResNetEncoder: expected [B, " + std::to_string(cfg_.in_channels) + ", H, W], got " +
        std::to_string(x.dim()) + "-D input" +
        (x.dim() == 4 ? " with " + std::to_string(x.size(1)) + " channels" : std::string()));
  torch::Tensor y = torch::relu(stem_norm_(stem_(x)));
  y = max_pool_3x3_stride2(y);
  y = stages_->forward(y);
  y = torch::adaptive_avg_pool2d(y, {cfg_.pool_grid, cfg_.pool_grid}).flatten(1);
  return torch::relu(fc_(y));
}

}  // namespace relnav
