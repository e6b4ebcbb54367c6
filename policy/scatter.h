// Segment reductions over dim 0, the PyTorch Geometric way: row i of `src`
// belongs to group index[i]. Used for HGT's per-target softmax and for graph
// pooling over the batch vector, so both share one tested implementation.
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace relnav {

// src: [E, ...]; index: [E] int64 in [0, dim_size). Results: [dim_size, ...].
// Empty groups give 0 in every reduction (never NaN or -inf).
torch::Tensor scatter_sum(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size);
torch::Tensor scatter_mean(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size);
torch::Tensor scatter_max(const torch::Tensor& src, const torch::Tensor& index, int64_t dim_size);
// Number of rows in each group, in src's dtype: [dim_size].
torch::Tensor scatter_count(const torch::Tensor& index, int64_t dim_size,
                            const torch::TensorOptions& options);

// Softmax of the rows of each group, computed per trailing column: [E, ...].
// Stable for large finite logits (the group max is subtracted first).
torch::Tensor scatter_softmax(const torch::Tensor& src, const torch::Tensor& index,
                              int64_t dim_size);

}  // namespace relnav
