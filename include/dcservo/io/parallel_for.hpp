// dcservo/io/parallel_for.hpp — runs body(i) for i = 0 … count−1 on `jobs`
// threads (the edge: threads never enter the numeric core's step path).
//
// Work is handed out one index at a time from a shared counter, so uneven
// runs balance themselves; which thread runs which index is unspecified, so
// body(i) must depend only on i (seed per-index generators from i). The
// first exception thrown by any body stops the hand-out and is rethrown in
// the caller after every thread has joined. jobs = 0 means one per hardware
// thread; jobs = 1 runs in the calling thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace dcservo::io {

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
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace dcservo::io
