#include "rt/serial_hardware.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/random.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "rt/refusal.hpp"
#include "rt/clock.hpp"

namespace dcservo::rt {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    default: return B0;
  }
}

/// A random non-zero 64-bit session id (getrandom; the clock as a fallback).
std::uint64_t new_session_id() noexcept {
  std::uint64_t id = 0;
  if (::getrandom(&id, sizeof id, 0) != ssize_t(sizeof id)) id = std::uint64_t(now_ns()) * 0x9E3779B97F4A7C15ull;
  return id == 0 ? 1 : id;
}

}  // namespace

SerialHardware::SerialHardware(const Endpoint& endpoint) : text_(endpoint.text) {
  const speed_t speed = baud_constant(endpoint.baud);
  if (speed == B0)
    throw refusal("--hardware '" + text_ + "': baud " + std::to_string(endpoint.baud) +
                          " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1000000, 2000000");
  fd_ = open_serial_device(endpoint);  // a character device only (endpoint.hpp)
  termios t{};
  if (tcgetattr(fd_, &t) == 0) {
    cfmakeraw(&t);
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    t.c_cflag |= CLOCAL | CREAD;
    tcsetattr(fd_, TCSANOW, &t);
  }
}

SerialHardware::~SerialHardware() {
  if (fd_ >= 0) ::close(fd_);
}

bool SerialHardware::write_line(const char* text, std::size_t n) noexcept {
  std::size_t done = 0;
  const std::int64_t give_up = now_ns() + 5'000'000;
  while (done < n) {
    const ssize_t w = ::write(fd_, text + done, n - done);
    if (w > 0) {
      done += std::size_t(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (now_ns() > give_up) return false;
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, 1);
  }
  return true;
}

bool SerialHardware::read_line(std::int64_t deadline_ns) noexcept {
  for (;;) {
    if (void* nl = std::memchr(buffer_, '\n', buffered_)) {
      const std::size_t len = std::size_t(static_cast<char*>(nl) - buffer_);
      const std::size_t copy = std::min(len, sizeof line_ - 1);
      std::memcpy(line_, buffer_, copy);
      line_[copy] = '\0';
      if (copy > 0 && line_[copy - 1] == '\r') line_[copy - 1] = '\0';
      std::memmove(buffer_, buffer_ + len + 1, buffered_ - len - 1);
      buffered_ -= len + 1;
      return true;
    }
    if (buffered_ == sizeof buffer_) buffered_ = 0;  // a line longer than the buffer: drop it
    const std::int64_t left = deadline_ns - now_ns();
    if (left <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    timespec t{left / 1'000'000'000, left % 1'000'000'000};
    if (::ppoll(&p, 1, &t, nullptr) <= 0) continue;
    const ssize_t r = ::read(fd_, buffer_ + buffered_, sizeof buffer_ - buffered_);
    if (r > 0) buffered_ += std::size_t(r);
    else if (r == 0 || (errno != EAGAIN && errno != EINTR)) return false;  // hang-up
  }
}

BoardInfo SerialHardware::hello(std::uint64_t sample_time_ns, double timeout_s) {
  std::snprintf(session_, sizeof session_, "%016llx", (unsigned long long)new_session_id());
  char out[80];
  const unsigned long long us = (unsigned long long)(sample_time_ns / 1000);
  const int n = std::snprintf(out, sizeof out, "H %d %s %llu\n", kSerialProtocolVersion, session_, us);
  const std::int64_t give_up = now_ns() + std::int64_t(timeout_s * 1e9);
  while (now_ns() < give_up) {
    write_line(out, std::size_t(n));
    const std::int64_t retry = std::min(give_up, now_ns() + 200'000'000);
    while (read_line(retry)) {
      int version = 0;
      char session[20] = "";
      unsigned long long board_us = 0;
      long counts = 0, limit_mv = 0;
      if (line_[0] != 'H' || std::sscanf(line_, "H %d", &version) != 1) {
        ++counters_.ignored;
        continue;
      }
      if (version != kSerialProtocolVersion)
        throw refusal("--hardware '" + text_ + "': the board speaks serial protocol version " +
                              std::to_string(version) + ", this dcservo speaks version " +
                              std::to_string(kSerialProtocolVersion) + " (docs/hardware.md)");
      if (std::sscanf(line_, "H %d %19s %llu %ld %ld", &version, session, &board_us, &counts, &limit_mv) != 5 ||
          std::strcmp(session, session_) != 0) {
        ++counters_.ignored;  // malformed, or the answer to another host's hello
        continue;
      }
      if (board_us != us)
        throw refusal("--hardware '" + text_ + "': the board runs a sample time of " +
                              std::to_string(board_us) + " µs, the scenario " + std::to_string(us) + " µs");
      if (counts < 1 || limit_mv <= 0)
        throw refusal("--hardware '" + text_ + "': the board reports counts_per_rev = " +
                              std::to_string(counts) + " and a voltage limit of " + std::to_string(limit_mv) +
                              " mV (need ≥ 1 and > 0)");
      return {std::uint16_t(version), board_us * 1000, int(counts), double(limit_mv) * 1e-3};
    }
  }
  throw refusal("--hardware '" + text_ + "': no board answered the hello within " +
                        std::to_string(timeout_s) + " s");
}

EncoderReading SerialHardware::read_encoder(std::int64_t deadline_ns) noexcept {
  ++sequence_;
  ++counters_.requests;
  char out[48];
  const int n = std::snprintf(out, sizeof out, "S %s %" PRIu32 "\n", session_, sequence_);
  EncoderReading reading;
  if (!write_line(out, std::size_t(n))) {
    reading.status = HardwareStatus::disconnected;
    ++counters_.lost;
    return reading;
  }
  while (read_line(deadline_ns)) {
    char session[20] = "";
    unsigned long seq = 0;
    long long counts = 0, time_us = 0;
    unsigned faults = 0;
    if (line_[0] == '#' ||
        std::sscanf(line_, "E %19s %lu %lld %lld %u", session, &seq, &counts, &time_us, &faults) != 5 ||
        std::strcmp(session, session_) != 0) {
      ++counters_.ignored;
      continue;
    }
    if (std::uint32_t(seq) != sequence_) {
      ++(std::uint32_t(seq) == last_answered_ ? counters_.duplicate : counters_.late);
      continue;
    }
    last_answered_ = sequence_;
    ++counters_.answers;
    reading.counts = counts;
    reading.time_ns = time_us * 1000;
    reading.faults = faults;
    reading.status = HardwareStatus::ok;
    return reading;
  }
  ++counters_.lost;
  return reading;
}

HardwareStatus SerialHardware::write_voltage(double voltage_v) noexcept {
  char out[64];
  const long mv = std::isfinite(voltage_v) ? std::lround(voltage_v * 1000.0) : 0;
  const int n = std::snprintf(out, sizeof out, "V %s %" PRIu32 " %ld\n", session_, sequence_, mv);
  return write_line(out, std::size_t(n)) ? HardwareStatus::ok : HardwareStatus::disconnected;
}

void SerialHardware::bye() noexcept {
  write_voltage(0.0);
  char out[32];
  const int n = std::snprintf(out, sizeof out, "B %s\n", session_);
  write_line(out, std::size_t(n));
}

}  // namespace dcservo::rt
