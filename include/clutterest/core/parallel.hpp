#pragma once
// Parallel-for over independent items (objects, scenes). Each item is processed by exactly one
// call f(i); as long as f(i) depends on i only (seed it with derive_seed(seed, i)), the results
// do not depend on the thread count.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

/// Number of threads to use for a request of `threads` (0 = hardware concurrency).
inline int resolve_threads(int threads) {
  CLUTTEREST_CHECK(threads >= 0, "thread count must be >= 0 (0 = all cores), got " + std::to_string(threads));
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return threads;
}

/// Calls f(i) for i in [0, n) on up to `threads` threads (0 = all cores). Items are handed out
/// dynamically; the first exception thrown by any item is rethrown after all threads joined.
template <class F>
void parallel_for(std::size_t n, int threads, F&& f) {
  const int t = static_cast<int>(std::min<std::size_t>(resolve_threads(threads), n));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(t - 1));
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace clutterest
