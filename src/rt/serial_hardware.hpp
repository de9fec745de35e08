// src/rt/serial_hardware.hpp — HardwareInterface over a serial line to a
// small board (an Arduino or SimpleFOC board reading the encoder and driving
// an H-bridge); the line protocol is in docs/hardware.md "Serial protocol":
// ASCII lines ending in '\n' (version 2; <session>: 16 lowercase hex digits,
// a random non-zero id the host picks at each hello, getrandom),
//   host  H 2 <session> <sample_time_us>    board  H 2 <session> <sample_time_us> <counts_per_rev> <voltage_limit_mV>
//   host  S <session> <seq>                 board  E <session> <seq> <counts> <time_us> <faults>
//   host  V <session> <seq> <millivolts>    (no answer; held until the next V)
//   host  B <session>                       (0 V, end of session)
// Board lines starting with '#', lines that do not parse and lines of another
// session are ignored (counted). An H line of another version, or of this
// version with another sample time, refuses the board. The device is opened
// raw (termios), 8N1, at the endpoint's baud.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "rt/link.hpp"

namespace dcservo::rt {

inline constexpr int kSerialProtocolVersion = 2;

class SerialHardware final : public Link {
 public:
  explicit SerialHardware(const Endpoint& endpoint);  // throws ConfigError
  ~SerialHardware() override;

  BoardInfo hello(std::uint64_t sample_time_ns, double timeout_s) override;
  EncoderReading read_encoder(std::int64_t deadline_ns) noexcept override;
  HardwareStatus write_voltage(double voltage_v) noexcept override;
  void bye() noexcept override;
  [[nodiscard]] const LinkCounters& counters() const noexcept override { return counters_; }

 private:
  bool write_line(const char* text, std::size_t n) noexcept;
  /// The next complete line into line_ (without '\n') by deadline_ns; false on timeout.
  bool read_line(std::int64_t deadline_ns) noexcept;
  int fd_ = -1;
  std::string text_;
  char session_[17] = "0000000000000000";  // this session's id (hex), chosen at hello
  std::uint32_t sequence_ = 0, last_answered_ = 0;
  char buffer_[512]{};
  std::size_t buffered_ = 0;
  char line_[256]{};
  LinkCounters counters_{};
};

}  // namespace dcservo::rt
