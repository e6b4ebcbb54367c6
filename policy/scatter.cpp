#include "policy/scatter.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace relnav {

namespace {

void check_args(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size,
                const char* fn) {
  if (index.dim() != 1 || index.scalar_type() != torch::kInt64)
    throw std::invalid_argument(std::string(fn) + ": index must be a 1-D int64 tensor");
  if (src.dim() < 1 || src.size(0) != index.size(0))
    throw std::invalid_argument(std::string(fn) + ": src has " +
                                std::to_string(src.dim() ? src.size(0) : 0) + " rows, index " +
                                std::to_string(index.size(0)));
  if (dim_size < 0) throw std::invalid_argument(std::string(fn) + ": negative dim_size");
}

std::vector<int64_t> out_shape(const torch::Tensor& src, int64_t dim_size) {
  std::vector<int64_t> shape = src.sizes().vec();
  shape[0] = dim_size;
  return shape;
}

// View of the per-group tensor [G] that broadcasts against [G, ...] of rank `rank`.
torch::Tensor broadcastable(const torch::Tensor& per_group, int64_t rank) {
  std::vector<int64_t> shape(static_cast<size_t>(rank), 1);
  shape[0] = per_group.size(0);
  return per_group.view(shape);
}

}  // namespace

torch::Tensor scatter_sum(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size) {
  check_args(src, index, dim_size, "scatter_sum");
  // Out-of-place index_add keeps autograd simple (no in-place on a leaf).
  return torch::zeros(out_shape(src, dim_size), src.options()).index_add(0, index, src);
}

torch::Tensor scatter_count(const torch::Tensor& index, int64_t dim_size,
                            const torch::TensorOptions& options) {
  return torch::zeros({dim_size}, options)
      .index_add(0, index, torch::ones({index.size(0)}, options));
}

torch::Tensor scatter_mean(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size) {
  check_args(src, index, dim_size, "scatter_mean");
  const torch::Tensor count = scatter_count(index, dim_size, src.options());
  // clamp: an empty group has sum 0, so it becomes 0 / 1 = 0 rather than NaN.
  return scatter_sum(src, index, dim_size) / broadcastable(count.clamp_min(1), src.dim());
}

torch::Tensor scatter_max(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size) {
  check_args(src, index, dim_size, "scatter_max");
  std::vector<int64_t> idx_shape(static_cast<size_t>(src.dim()), 1);
  idx_shape[0] = index.size(0);
  const torch::Tensor idx = index.view(idx_shape).expand(src.sizes());
  // include_self=false: the zeros only survive in groups that received nothing.
  return torch::zeros(out_shape(src, dim_size), src.options())
      .scatter_reduce(0, idx, src, "amax", /*include_self=*/false);
}

torch::Tensor scatter_softmax(const torch::Tensor& src, const torch::Tensor& index,
                              int64_t dim_size) {
  check_args(src, index, dim_size, "scatter_softmax");
  // The shift cancels in the ratio, so it needs no gradient; detaching also
  // keeps the backward free of the max's tie-breaking.
  const torch::Tensor shift = scatter_max(src.detach(), index, dim_size).index_select(0, index);
  const torch::Tensor e = (src - shift).exp();
  // Each non-empty group holds its max, whose exp is 1, so the sum is >= 1.
  return e / scatter_sum(e, index, dim_size).index_select(0, index);
}

}  // namespace relnav
