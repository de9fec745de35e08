// src/rt/clock.hpp — CLOCK_MONOTONIC in nanoseconds, and absolute sleeps on it
// (clock_nanosleep with TIMER_ABSTIME, retried after signals).
#pragma once

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace dcservo::rt {

[[nodiscard]] inline std::int64_t now_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

/// Sleeps until CLOCK_MONOTONIC reaches t_ns; returns false when a signal
/// interrupted the sleep and `interrupted` says to stop.
template <typename Interrupted>
bool sleep_until_ns(std::int64_t t_ns, Interrupted&& interrupted) noexcept {
  timespec t{};
  t.tv_sec = t_ns / 1'000'000'000;
  t.tv_nsec = t_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR)
    if (interrupted()) return false;
  return true;
}

inline void sleep_until_ns(std::int64_t t_ns) noexcept {
  sleep_until_ns(t_ns, [] { return false; });
}

}  // namespace dcservo::rt
