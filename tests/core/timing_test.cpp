#include "clutterest/core/timing.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

using namespace clutterest;

namespace {
// Busy work the optimiser cannot drop.
double spin(int n) {
  volatile double x = 0.0;
  for (int i = 0; i < n; ++i) x = x + 1e-9 * i;
  return x;
}
}  // namespace

TEST_CASE("timing: wall time counts a sleep, CPU time counts work and not a sleep", "[core][timing]") {
  const auto t0 = std::chrono::steady_clock::now();
  const double thread0 = thread_cpu_seconds(), process0 = process_cpu_seconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK(seconds_since(t0) >= 0.05);
  CHECK(thread_cpu_seconds() - thread0 < 0.04);  // a sleeping thread spends (almost) no CPU

  const double before = thread_cpu_seconds();
  spin(50'000'000);
  const double work = thread_cpu_seconds() - before;
  CHECK(work > 0.0);
  // The process clock holds this thread's time too, to its accounting granularity (a 10 ms tick).
  const double thread1 = thread_cpu_seconds();
  const double process1 = process_cpu_seconds();
  CHECK(process1 - process0 >= thread1 - thread0 - 0.01);
  CHECK(seconds_since(std::chrono::steady_clock::now()) < 1.0);
}
