// src/rt/udp_hardware.hpp — HardwareInterface over the UDP protocol of
// src/rt/protocol.hpp (docs/hardware.md).
//
// open() connects a socket to the board; hello() exchanges protocol version
// and sample time and returns the board's counts_per_rev and voltage limit
// (ConfigError when the board speaks another version or runs another sample
// time, or nothing answers: nothing else is sent then). Per sample:
// read_encoder sends sample_req k and waits for sample k until the deadline;
// an answer to an earlier request is counted late, a second answer to the
// same request duplicate, a request without answer by the deadline lost.
// write_voltage sends voltage k. Counters are read after the run.
#pragma once

#include <cstdint>
#include <string>

#include "rt/link.hpp"
#include "rt/protocol.hpp"

namespace dcservo::rt {

class UdpHardware final : public Link {
 public:
  explicit UdpHardware(const Endpoint& endpoint);  // throws ConfigError / std::runtime_error
  ~UdpHardware() override;

  /// Handshake; throws ConfigError on a mismatch or no answer within timeout_s.
  BoardInfo hello(std::uint64_t sample_time_ns, double timeout_s) override;
  EncoderReading read_encoder(std::int64_t deadline_ns) noexcept override;
  HardwareStatus write_voltage(double voltage_v) noexcept override;
  /// 0 V and bye, each sent three times (UDP may lose one).
  void bye() noexcept override;
  [[nodiscard]] const LinkCounters& counters() const noexcept override { return counters_; }

 private:
  bool send(const Message& m) noexcept;
  int fd_ = -1;
  std::string text_;
  std::uint32_t sequence_ = 0;  // of the current sample
  std::uint64_t answered_ = 0;  // bit j: sample sequence_ − j was answered
  LinkCounters counters_{};
};

}  // namespace dcservo::rt
