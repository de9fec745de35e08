// dcservo/os/interrupt.hpp — SIGINT/SIGTERM as a clean stop of the CLI.
//
// run_interruptible(action) installs handlers for SIGINT and SIGTERM that
// only record the signal (async-signal-safe; a second signal kills at once:
// the handlers are one-shot). Long work calls throw_if_interrupted() (the
// simulation every kPollSamples samples, the writers between files, blocking
// waits on EINTR), which throws Interrupted; the stack unwinds, so every
// OutputDirectory removes its staging folder; then run_interruptible restores
// the default action and re-raises the signal, so the caller sees the process
// end by that signal.
#pragma once

#include <functional>
#include <stdexcept>

namespace dcservo::io {

class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal) : std::runtime_error("interrupted"), signal_(signal) {}
  [[nodiscard]] int signal() const noexcept { return signal_; }

 private:
  int signal_;
};

/// The signal recorded since the handlers were installed, or 0.
[[nodiscard]] int pending_interrupt() noexcept;
/// Records `signal` as if it had arrived (the Python module: a KeyboardInterrupt seen by the waiting
/// thread stops the work threads' polls), and forgets it again.
void request_interrupt(int signal) noexcept;
void clear_interrupt() noexcept;
/// Throws Interrupted if a signal was recorded.
void throw_if_interrupted();
/// Runs `action` with the handlers installed (see above); returns its status.
int run_interruptible(const std::function<int()>& action);

}  // namespace dcservo::io
