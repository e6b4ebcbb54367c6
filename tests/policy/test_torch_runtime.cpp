#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "policy/torch_runtime.h"

namespace relnav {
namespace {

torch::Tensor bytes_tensor(int64_t n) { return torch::empty({n}, torch::kUInt8); }

TEST(TensorPool, ServesTensorsAlignedAndReusesAFreedBlockForASizeInItsClass) {
  pool_tensor_memory();
  const TensorPoolStats before = tensor_pool_stats();
  {
    const torch::Tensor t = bytes_tensor(40000);
    const TensorPoolStats during = tensor_pool_stats();
    EXPECT_GE(during.live_bytes, before.live_bytes + 40000);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(t.data_ptr()) % 64, 0u);
  }
  const TensorPoolStats after = tensor_pool_stats();
  EXPECT_EQ(after.live_bytes, before.live_bytes);
  EXPECT_GE(after.idle_bytes, before.idle_bytes + 40000);
  // 40,000 and 38,000 bytes share a class (40,960): no new block.
  const uint64_t obtained = after.blocks_obtained;
  const torch::Tensor again = bytes_tensor(38000);
  EXPECT_EQ(tensor_pool_stats().blocks_obtained, obtained);
}

TEST(TensorPool, SizesThatChangeEveryStepStopObtainingBlocksOnceWarm) {
  pool_tensor_memory();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> log2_size(10, 22);  // 1 KiB to 4 MiB
  std::vector<torch::Tensor> window(8);
  auto churn = [&](int steps) {
    for (int s = 0; s < steps; ++s) {
      window[static_cast<size_t>(s) % window.size()] = bytes_tensor(static_cast<int64_t>(std::exp2(log2_size(rng))));
    }
  };
  churn(3000);
  const uint64_t warm = tensor_pool_stats().blocks_obtained;
  churn(3000);
  // Without reuse across sizes each of these 3,000 would be a new block.
  EXPECT_LE(tensor_pool_stats().blocks_obtained - warm, 30u);
}

TEST(TensorPool, IdleMemoryIsBoundedAndTheBlocksIdleLongestGoFirst) {
  pool_tensor_memory();
  // One block per class from 8 MiB to 128 MiB, freed in turn: 1.4 GiB in all,
  // never touched, so no page is faulted in.
  std::vector<int64_t> sizes;
  for (int64_t s = int64_t{8} << 20; s <= int64_t{128} << 20; s += s / 4) sizes.push_back(s);
  for (int64_t s : sizes) bytes_tensor(s);
  const TensorPoolStats stats = tensor_pool_stats();
  const size_t bound = std::max<size_t>(size_t{256} << 20, 2 * stats.peak_live_bytes);
  EXPECT_LE(stats.idle_bytes, bound);
  EXPECT_GT(stats.idle_bytes, size_t{128} << 20);
  // The last freed is kept; the first freed was handed back.
  const uint64_t obtained = stats.blocks_obtained;
  const torch::Tensor last = bytes_tensor(sizes.back());
  EXPECT_EQ(tensor_pool_stats().blocks_obtained, obtained);
  const torch::Tensor first = bytes_tensor(sizes.front());
  EXPECT_EQ(tensor_pool_stats().blocks_obtained, obtained + 1);
}

TEST(TensorPool, SetTorchThreadsInstallsItUnlessTheBuildIsSanitized) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a sanitized build keeps malloc's allocator, so ASan sees every tensor freed";
#endif
  set_torch_threads(1);
  const TensorPoolStats before = tensor_pool_stats();
  const torch::Tensor t = bytes_tensor(1 << 16);
  EXPECT_GE(tensor_pool_stats().live_bytes, before.live_bytes + (1 << 16));
}

}  // namespace
}  // namespace relnav
