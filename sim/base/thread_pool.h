// A fork-join pool: parallel_for hands out the items of [0, n) one at a time to
// whichever thread is free, the calling thread among them, so one slow item (a
// 3D reset next to plain steps) does not hold back a whole chunk. Work items
// must not share state, so results never depend on which thread ran what.
// Its threads come from, and go back to, a process-wide set of parked
// threads, so pools made one after another reuse the same threads (and their
// thread-local state) instead of starting new ones.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace relnav {

// Hardware threads, at least 1.
int num_cores();

class ThreadPool {
 public:
  explicit ThreadPool(int num_threads);  // 0 = hardware concurrency
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return num_threads_; }
  // fn(i, i + 1) for every i, on disjoint ranges; rethrows an exception an item threw.
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker();
  std::exception_ptr run_items(const std::function<void(int, int)>& fn, int n);

  int num_threads_;
  int running_ = 0;  // worker loops not yet returned (guarded by mu_)
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  unsigned long generation_ = 0;
  int pending_ = 0;
  std::atomic<int> next_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace relnav
