// src/rt/realtime.hpp — real-time scheduling for the calling thread when the
// system permits it: SCHED_FIFO at `priority`, then mlockall(MCL_CURRENT |
// MCL_FUTURE) (only with SCHED_FIFO: without privileges the locked-memory
// limit would make later allocations fail). When refused, `notice` is the
// one line to print and the thread keeps normal scheduling.
#pragma once

#include <string>

namespace dcservo::rt {

struct RealtimeSetup {
  bool sched_fifo = false;
  bool memory_locked = false;
  int priority = 0;
  std::string notice;  // empty when everything was granted
};

[[nodiscard]] RealtimeSetup enter_realtime(int priority, bool wanted = true) noexcept;

}  // namespace dcservo::rt
