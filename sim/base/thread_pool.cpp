#include "sim/base/thread_pool.h"

#include <algorithm>

namespace relnav {

namespace {

// The threads of pools that ended, kept for the next pools: a new pool takes
// them (and what they hold thread-locally, such as the 3D renderers) instead
// of starting threads, each of which got a fresh malloc arena, so that a loop
// of making and closing envs grew without bound.
class ParkedThreads {
 public:
  static ParkedThreads& get() {
    static ParkedThreads* parked = new ParkedThreads;  // never destroyed: its threads outlive static destructors
    return *parked;
  }
  // Runs `body` on a parked thread, or on a new one; `body` ends with
  // will_park(), so that its thread counts as parked before whoever waits
  // on the body's end goes on.
  void run(std::function<void()> body) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (idle_ > 0) {
        --idle_;
        tasks_.push_back(std::move(body));
        cv_.notify_one();
        return;
      }
    }
    std::thread([this, first = std::move(body)] {
      first();
      park();
    }).detach();
  }

  void will_park() {
    std::lock_guard<std::mutex> lock(mu_);
    ++idle_;
  }

 private:
  void park() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [&] { return !tasks_.empty(); });
      std::function<void()> body = std::move(tasks_.back());
      tasks_.pop_back();
      lock.unlock();
      body();
      lock.lock();
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::function<void()>> tasks_;
  int idle_ = 0;  // threads waiting in park() and not yet handed a task
};

}  // namespace

int num_cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads <= 0) num_threads = num_cores();
  num_threads_ = num_threads;
  running_ = num_threads_ - 1;
  for (int i = 1; i < num_threads_; ++i)
    ParkedThreads::get().run([this] {
      worker();
      ParkedThreads::get().will_park();
      std::lock_guard<std::mutex> lock(mu_);
      if (--running_ == 0) done_cv_.notify_all();
    });
}

ThreadPool::~ThreadPool() {
  std::unique_lock<std::mutex> lock(mu_);
  stop_ = true;
  start_cv_.notify_all();
  done_cv_.wait(lock, [&] { return running_ == 0; });
}

std::exception_ptr ThreadPool::run_items(const std::function<void(int, int)>& fn, int n) {
  std::exception_ptr err;
  for (int i = next_.fetch_add(1); i < n; i = next_.fetch_add(1)) {
    try {
      fn(i, i + 1);
    } catch (...) {
      if (!err) err = std::current_exception();
    }
  }
  return err;
}

void ThreadPool::worker() {
  unsigned long seen = 0;
  for (;;) {
    const std::function<void(int, int)>* job;
    int n;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      n = job_n_;
    }
    std::exception_ptr err = run_items(*job, n);
    std::lock_guard<std::mutex> lock(mu_);
    if (err && !error_) error_ = err;
    if (--pending_ == 0) done_cv_.notify_all();
  }
}

void ThreadPool::parallel_for(int n, const std::function<void(int, int)>& fn) {
  if (n <= 0) return;
  if (num_threads_ == 1) {
    fn(0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = &fn;
    job_n_ = n;
    next_ = 0;
    pending_ = num_threads_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  start_cv_.notify_all();
  std::exception_ptr err = run_items(fn, n);
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [&] { return pending_ == 0; });
  if (!err) err = error_;
  job_ = nullptr;
  if (err) std::rethrow_exception(err);
}

}  // namespace relnav
