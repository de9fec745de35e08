// dcservo/os/progress.hpp — one progress line on stderr for the CLI's long
// commands (`paper`, sweeps, tuning).
//
// The line is drawn only when it is wanted: stderr is a terminal, the
// environment variable CI is unset or empty, TERM is not "dumb", and the
// command was not given --quiet. Otherwise every call is a no-op, so a
// caller reports progress unconditionally. The line is redrawn in place
// ("\r", then the line, then "\x1b[K" to clear the rest) at most ten times
// per second and erased by finish() or the destructor, so the terminal keeps
// only the command's own output. advance() may be called from several threads.
//
//   ProgressLine bar("paper", 16, !quiet);   // label, total steps
//   bar.advance("case-1-1 encoder");          // one step done, what was done
//   bar.finish();
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>

namespace dcservo::io {

/// True when a progress line should be drawn on stderr: stderr is a terminal,
/// CI is unset or empty and TERM is not "dumb". `quiet` (--quiet) forces false.
[[nodiscard]] bool progress_wanted(bool quiet = false);

class ProgressLine {
 public:
  /// A line labelled `label` counting to `total` steps, drawn on std::cerr if
  /// `enabled` (normally progress_wanted(quiet)).
  ProgressLine(std::string label, std::size_t total, bool enabled);
  /// The same on any stream (tests).
  ProgressLine(std::string label, std::size_t total, bool enabled, std::ostream& out);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// `steps` more steps done; `what` names the current step ("case-1-1 encoder").
  void advance(std::string_view what = {}, std::size_t steps = 1);
  /// Names what is running now without counting a step ("drawing figures").
  void status(std::string_view what);
  /// Sets the number of steps when it is known only once the work starts.
  void set_total(std::size_t total);
  /// Erases the line (once; later calls do nothing).
  void finish();

  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  [[nodiscard]] std::size_t done() const noexcept { return done_; }

  /// The line for `done` of `total` steps: "label [#####.....]  5/10  what" (no control characters).
  [[nodiscard]] static std::string render(std::string_view label, std::size_t done, std::size_t total,
                                          std::string_view what, std::size_t width = 24);

 private:
  void draw_locked(bool force);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  std::ostream& out_;
  std::mutex mutex_;
  std::size_t done_ = 0;
  std::string what_;
  bool drawn_ = false;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace dcservo::io
