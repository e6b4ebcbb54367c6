// A fork-join pool: parallel_for splits [0, n) into one contiguous chunk per
// thread, the calling thread taking the first. Chunking depends only on n and the
// thread count, and work items must not share state, so results never depend
// on scheduling.
#pragma once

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
  // fn(begin, end) on disjoint ranges; rethrows the first exception a chunk threw.
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker(int index);

  int num_threads_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  unsigned long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace relnav
