#include "dcservo/os/progress.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>

#include <unistd.h>

namespace dcservo::io {

bool progress_wanted(bool quiet) {
  if (quiet) return false;
  if (const char* ci = std::getenv("CI"); ci != nullptr && *ci != '\0') return false;
  if (const char* term = std::getenv("TERM"); term != nullptr && std::string_view(term) == "dumb") return false;
  return ::isatty(STDERR_FILENO) == 1;
}

ProgressLine::ProgressLine(std::string label, std::size_t total, bool enabled)
    : ProgressLine(std::move(label), total, enabled, std::cerr) {}

ProgressLine::ProgressLine(std::string label, std::size_t total, bool enabled, std::ostream& out)
    : label_(std::move(label)), total_(total), enabled_(enabled), out_(out) {}

ProgressLine::~ProgressLine() { finish(); }

std::string ProgressLine::render(std::string_view label, std::size_t done, std::size_t total, std::string_view what,
                                 std::size_t width) {
  const std::size_t shown = std::min(done, total);
  const std::size_t filled = total == 0 ? width : shown * width / total;
  std::string line(label);
  line += " [";
  line.append(filled, '#');
  line.append(width - filled, '.');
  line += "] " + std::to_string(shown) + "/" + std::to_string(total);
  if (!what.empty()) {
    line += "  ";
    line += what;
  }
  return line;
}

void ProgressLine::draw_locked(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  out_ << '\r' << render(label_, done_, total_, what_) << "\x1b[K" << std::flush;
  drawn_ = true;
  last_draw_ = now;
}

void ProgressLine::advance(std::string_view what, std::size_t steps) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  done_ += steps;
  if (!what.empty()) what_ = std::string(what);
  draw_locked(done_ >= total_);
}

void ProgressLine::status(std::string_view what) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  what_ = std::string(what);
  draw_locked(true);
}

void ProgressLine::set_total(std::size_t total) {
  const std::lock_guard lock(mutex_);
  total_ = total;
}

void ProgressLine::finish() {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (drawn_) out_ << "\r\x1b[K" << std::flush;
}

}  // namespace dcservo::io
