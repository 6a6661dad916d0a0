#pragma once
// A fixed pool of threads for the Monte-Carlo seeds of one evaluation. The caller's thread takes
// part, so a pool of n threads starts n - 1. Tasks are handed out by index; each writes its own
// result slot, so what a parallel_for computes does not depend on which thread ran which index.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace decotune::tuning::detail {

class ThreadPool {
 public:
  /// `threads` >= 1 threads in all (the caller's among them), or as many as the system lets
  /// start: a thread it refuses (memory for its stack, a thread limit) is not an error, since
  /// what a parallel_for computes does not depend on the number of threads.
  explicit ThreadPool(int threads) {
    const int extra = threads > 1 ? threads - 1 : 0;
    workers_.reserve(static_cast<std::size_t>(extra));
    for (int i = 0; i < extra; ++i) {
      try {
        workers_.emplace_back([this] { work(); });
      } catch (...) {  // std::system_error, or std::bad_alloc for the thread's state
        break;         // the threads started so far do the work
      }
    }
  }
  ~ThreadPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int threads() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  /// Runs task(i) once for every i in [0, n) and returns when all are done. If tasks throw, the
  /// exception of the lowest such index is rethrown (after every task has finished). Calls from
  /// several threads at once are run one after the other.
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) {
    std::lock_guard run_lock(run_mutex_);
    if (n == 0) return;
    if (workers_.empty() || n == 1) {
      for (std::size_t i = 0; i < n; ++i) task(i);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      task_ = &task;
      count_ = n;
      next_.store(0, std::memory_order_relaxed);
      pending_ = workers_.size();
      error_ = nullptr;
      error_index_ = n;
      ++generation_;
    }
    start_.notify_all();
    drain();
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    task_ = nullptr;
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void drain() {
    for (;;) {
      const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
      if (i >= count_) return;
      try {
        (*task_)(i);
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (i < error_index_) {
          error_ = std::current_exception();
          error_index_ = i;
        }
      }
    }
  }

  void work() {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      drain();
      std::lock_guard lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex run_mutex_;  // one parallel_for at a time
  std::mutex mutex_;
  std::condition_variable start_, done_;
  std::vector<std::thread> workers_;
  // The current parallel_for: written under mutex_ before generation_ moves on, so a worker that
  // saw the new generation reads them safely.
  const std::function<void(std::size_t)>* task_{nullptr};
  std::size_t count_{0};
  std::atomic<std::size_t> next_{0};
  std::size_t pending_{0};  // workers still in the current generation
  std::uint64_t generation_{0};
  bool stop_{false};
  std::exception_ptr error_;
  std::size_t error_index_{0};
};

}  // namespace decotune::tuning::detail
