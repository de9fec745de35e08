#include "rt/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace dcservo::rt {

RealtimeSetup enter_realtime(int priority, bool wanted) noexcept {
  RealtimeSetup s;
  if (!wanted) {
    s.notice = "notice: real-time scheduling not requested; running with normal scheduling";
    return s;
  }
  try {
    sched_param p{};
    p.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      s.notice = std::string("notice: no real-time privileges (SCHED_FIFO: ") + std::strerror(errno) +
                 "); running with normal scheduling, expect more jitter";
      return s;
    }
    s.sched_fifo = true;
    s.priority = priority;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      s.notice = std::string("notice: SCHED_FIFO granted, memory not locked (mlockall: ") + std::strerror(errno) + ")";
    else
      s.memory_locked = true;
  } catch (...) {
  }
  return s;
}

}  // namespace dcservo::rt
