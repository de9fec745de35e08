// dcservo/os/parallel_for.hpp — runs body(i) for i = 0 … count−1 on `jobs`
// threads (the edge: threads never enter the numeric core's step path).
//
// Work is handed out one index at a time from a shared counter, so uneven
// runs balance themselves; which thread runs which index is unspecified, so
// body(i) must depend only on i (seed per-index generators from i). The
// first exception thrown by any body stops the hand-out and is rethrown in
// the caller after every thread has joined. jobs = 0 means one per hardware
// thread; jobs = 1 runs in the calling thread. A thread the system refuses to
// start (std::system_error) stops the hand-out: the threads started are
// joined and a std::runtime_error says so (exit status 1 at the CLI).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "dcservo/os/config_error.hpp"

namespace dcservo::io {

/// The largest --jobs accepted: 4 × the hardware threads, at least 256.
[[nodiscard]] inline unsigned max_jobs() noexcept {
  return std::max(256U, 4U * std::max(1U, std::thread::hardware_concurrency()));
}

/// Refuses jobs above max_jobs() (ConfigError naming `option` and the range, exit status 2).
inline void check_jobs(unsigned jobs, const char* option) {
  if (jobs > max_jobs())
    throw ConfigError(option, 0, 0, "", std::to_string(jobs) + " threads out of range (allowed: 0 = one per hardware thread, or 1 … " +
                                            std::to_string(max_jobs()) + ")");
}

namespace detail {
/// For tests only: DCSERVO_TEST_THREAD_START_FAILS=N makes the start of worker thread N (1, 2, …) fail
/// as std::thread does when the system refuses a thread (std::system_error, EAGAIN).
inline void test_thread_start(std::size_t t) {
  static const long fail_at = [] {
    const char* e = std::getenv("DCSERVO_TEST_THREAD_START_FAILS");
    return e ? std::atol(e) : 0L;
  }();
  if (fail_at > 0 && t >= std::size_t(fail_at))
    throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again), "thread start refused (test)");
}
}  // namespace detail

/// Number of worker threads for a requested count (0 → hardware threads, at least 1).
[[nodiscard]] inline unsigned resolve_jobs(unsigned jobs) noexcept {
  if (jobs > 0) return jobs;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? hw : 1U;
}

template <typename Body>
void parallel_for(std::size_t count, unsigned jobs, Body&& body) {
  const std::size_t threads = std::min<std::size_t>(resolve_jobs(jobs), count);
  if (threads <= 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) return;
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed.store(true, std::memory_order_relaxed);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  try {
    for (std::size_t t = 1; t < threads; ++t) {
      detail::test_thread_start(t);
      pool.emplace_back(worker);
    }
  } catch (const std::system_error& e) {  // the system refused a thread: stop the others, report
    failed.store(true);
    for (auto& th : pool) th.join();
    throw std::runtime_error("cannot start worker thread " + std::to_string(pool.size() + 1) + " of " +
                             std::to_string(threads) + " (" + e.what() + "); pass a smaller --jobs");
  }
  worker();
  for (auto& th : pool) th.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace dcservo::io
