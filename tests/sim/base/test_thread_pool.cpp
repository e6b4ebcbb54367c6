#include "sim/base/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <filesystem>
#include <iterator>
#include <chrono>
#include <thread>
#include <stdexcept>
#include <vector>

namespace relnav {
namespace {

TEST(ThreadPool, EveryIndexRunsExactlyOnce) {
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    for (int n : {0, 1, 2, 7, 100}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
      pool.parallel_for(n, [&](int b, int e) {
        for (int i = b; i < e; ++i) hits[static_cast<size_t>(i)]++;
      });
      for (auto& h : hits) EXPECT_EQ(h.load(), 1);
    }
  }
}

TEST(ThreadPool, OneSlowItemDoesNotHoldBackTheOthers) {
  // Item 0 waits for item 1. Handed out in contiguous chunks, item 1 would
  // queue behind item 0 on the same thread; handed out one at a time, the
  // other thread takes it.
  ThreadPool pool(2);
  std::atomic<bool> one_done{false}, waited_in_vain{false};
  pool.parallel_for(4, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      if (i == 1) one_done = true;
      if (i != 0) continue;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (!one_done && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
      waited_in_vain = !one_done;
    }
  });
  EXPECT_FALSE(waited_in_vain.load());
}

TEST(ThreadPool, RethrowsAChunksException) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.parallel_for(10,
                                 [](int b, int) {
                                   if (b > 0) throw std::runtime_error("boom");
                                 }),
               std::runtime_error);
  // Still usable afterwards.
  std::atomic<int> sum{0};
  pool.parallel_for(10, [&](int b, int e) { sum += e - b; });
  EXPECT_EQ(sum.load(), 10);
}

// A pool made after another ended runs on threads parked by it, not new
// ones: their thread-local state (the 3D renderers) and malloc arenas are
// reused.
TEST(ThreadPool, PoolsOneAfterAnotherStartNoNewThreads) {
  auto threads_now = [] {
    return std::distance(std::filesystem::directory_iterator("/proc/self/task"), std::filesystem::directory_iterator());
  };
  auto use_pool = [](int threads) {
    ThreadPool pool(threads);
    std::atomic<int> arrived{0};
    pool.parallel_for(threads, [&](int, int) {  // each item waits for all threads: each thread runs one
      ++arrived;
      while (arrived.load() < threads) std::this_thread::yield();
    });
  };
  use_pool(4);
  const auto before = threads_now();
  for (int k = 0; k < 50; ++k) use_pool(k % 2 ? 4 : 2);
  EXPECT_EQ(threads_now(), before);
  // Two pools at once take threads of their own.
  ThreadPool a(2), b(2);
  std::atomic<int> sum{0};
  a.parallel_for(10, [&](int x, int y) { sum += y - x; });
  b.parallel_for(10, [&](int x, int y) { sum += y - x; });
  EXPECT_EQ(sum.load(), 20);
}

}  // namespace
}  // namespace relnav
