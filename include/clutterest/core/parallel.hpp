#pragma once
// Parallel-for over independent items (objects, scenes). Each item is processed by exactly one
// call f(i); as long as f(i) depends on i only (seed it with derive_seed(seed, i)), the results
// do not depend on the thread count.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

/// Number of threads to use for a request of `threads` (0 = hardware concurrency).
inline int resolve_threads(int threads) {
  CLUTTEREST_CHECK(threads >= 0, "thread count must be >= 0 (0 = all cores), got " + std::to_string(threads));
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return threads;
}

/// A fixed set of worker threads for loops that repeat many times a second (a training step runs
/// four per batch): `run(n, f)` keeps parallel_for's contract (every item exactly once, handed out
/// dynamically, the first exception rethrown after all items stopped) without starting and
/// joining threads on every call. One run at a time: concurrent callers wait for each other, and a
/// run started from inside one of this pool's items runs serially in the calling thread.
class ThreadPool {
 public:
  /// `threads` in all, the calling thread included (0 = all cores): threads - 1 workers.
  explicit ThreadPool(int threads) : size_(resolve_threads(threads)) {
    workers_.reserve(static_cast<std::size_t>(size_ - 1));
    for (int k = 1; k < size_; ++k) workers_.emplace_back([this] { work(); });
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }

  int size() const { return size_; }

  template <class F>
  void run(std::size_t n, F&& f) {
    if (n == 0) return;
    if (workers_.empty() || n == 1 || inside() == this) {
      for (std::size_t i = 0; i < n; ++i) f(i);
      return;
    }
    std::lock_guard<std::mutex> one_run(run_m_);
    using Fn = std::remove_reference_t<F>;
    {
      std::lock_guard<std::mutex> lock(m_);
      item_ = const_cast<void*>(static_cast<const void*>(std::addressof(f)));
      call_ = [](void* g, std::size_t i) { (*static_cast<Fn*>(g))(i); };
      n_ = n;
      next_.store(0);
      error_ = nullptr;
      pending_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
    {
      const Inside in(this);
      drain();
    }
    std::exception_ptr error;
    {
      std::unique_lock<std::mutex> lock(m_);
      done_.wait(lock, [this] { return pending_ == 0; });
      error = error_;
      error_ = nullptr;
    }
    if (error) std::rethrow_exception(error);
  }

 private:
  struct Inside {  // marks the current thread as running this pool's items
    ThreadPool* before;
    explicit Inside(ThreadPool* p) : before(inside()) { inside() = p; }
    ~Inside() { inside() = before; }
  };
  static ThreadPool*& inside() {
    thread_local ThreadPool* p = nullptr;
    return p;
  }

  void drain() {
    for (;;) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= n_) return;
      try {
        call_(item_, i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m_);
        if (!error_) error_ = std::current_exception();
        next_.store(n_);
      }
    }
  }

  void work() {
    const Inside in(this);
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(m_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      drain();
      std::lock_guard<std::mutex> lock(m_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  int size_;
  std::vector<std::thread> workers_;
  std::mutex m_, run_m_;
  std::condition_variable wake_, done_;
  void* item_ = nullptr;
  void (*call_)(void*, std::size_t) = nullptr;
  std::size_t n_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

/// A ThreadPool owned by a copyable object (a trainer): made on first use for the requested
/// thread count, made again when the count changes; a copy starts without one.
class ThreadPoolSlot {
 public:
  ThreadPoolSlot() = default;
  ThreadPoolSlot(const ThreadPoolSlot&) {}
  ThreadPoolSlot& operator=(const ThreadPoolSlot&) { return *this; }
  ThreadPoolSlot(ThreadPoolSlot&&) noexcept = default;
  ThreadPoolSlot& operator=(ThreadPoolSlot&&) noexcept = default;

  ThreadPool& get(int threads) {
    const int t = resolve_threads(threads);
    if (!pool_ || pool_->size() != t) {
      pool_.reset();  // its workers joined before new ones start
      pool_ = std::make_unique<ThreadPool>(t);
    }
    return *pool_;
  }

 private:
  std::unique_ptr<ThreadPool> pool_;
};

/// Calls f(i) for i in [0, n) on up to `threads` threads (0 = all cores). Items are handed out
/// dynamically; the first exception thrown by any item is rethrown after all threads joined.
/// The threads live for this call only; a loop that runs many times a second keeps a ThreadPool.
template <class F>
void parallel_for(std::size_t n, int threads, F&& f) {
  const int t = static_cast<int>(std::min<std::size_t>(resolve_threads(threads), n));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  ThreadPool(t).run(n, f);
}

}  // namespace clutterest
