// src/rt/serial_hardware.hpp — HardwareInterface over a serial line to a
// small board (an Arduino or SimpleFOC board reading the encoder and driving
// an H-bridge); the line protocol is in docs/hardware.md "Serial protocol":
// ASCII lines ending in '\n',
//   host  H <version> <sample_time_us>      board  H <version> <sample_time_us> <counts_per_rev> <voltage_limit_mV>
//   host  S <seq>                           board  E <seq> <counts> <time_us> <faults>
//   host  V <seq> <millivolts>              (no answer; held until the next V)
//   host  B                                 (0 V, end of session)
// Board lines starting with '#' and lines that do not parse are ignored
// (counted). The device is opened raw (termios), 8N1, at the endpoint's baud.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "rt/link.hpp"

namespace dcservo::rt {

inline constexpr int kSerialProtocolVersion = 1;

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
  std::uint32_t sequence_ = 0, last_answered_ = 0;
  char buffer_[512]{};
  std::size_t buffered_ = 0;
  char line_[256]{};
  LinkCounters counters_{};
};

}  // namespace dcservo::rt
