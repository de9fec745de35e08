#include "dcservo/os/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace dcservo::io {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void record_signal(int sig) { g_signal = sig; }

void install(int sig) {
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // no SA_RESTART: blocking calls return EINTR
  sigaction(sig, &sa, nullptr);
}
void restore(int sig) {
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sigaction(sig, &sa, nullptr);
}
}  // namespace

int pending_interrupt() noexcept { return int(g_signal); }

void request_interrupt(int signal) noexcept { g_signal = signal; }
void clear_interrupt() noexcept { g_signal = 0; }

void throw_if_interrupted() {
  if (const int s = pending_interrupt()) throw Interrupted(s);
}

int run_interruptible(const std::function<int()>& action) {
  g_signal = 0;
  install(SIGINT);
  install(SIGTERM);
  int sig = 0;
  int status = 0;
  try {
    status = action();
  } catch (const Interrupted& e) {
    sig = e.signal();
  } catch (...) {
    restore(SIGINT);
    restore(SIGTERM);
    throw;
  }
  restore(SIGINT);
  restore(SIGTERM);
  if (sig == 0) sig = pending_interrupt();
  if (sig != 0) {
    std::raise(sig);
    return 128 + sig;
  }
  return status;
}

}  // namespace dcservo::io
