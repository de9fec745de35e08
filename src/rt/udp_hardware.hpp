// src/rt/udp_hardware.hpp — HardwareInterface over the UDP protocol of
// src/rt/protocol.hpp (docs/hardware.md).
//
// The constructor connects a socket to the board (so the kernel drops
// datagrams from any other address); hello() picks a random session id
// (never 0), exchanges protocol version and sample time and returns the
// board's counts_per_rev and voltage limit (ConfigError when the board speaks
// another version, runs another sample time, reports counts_per_rev outside
// 1 to 2^31 − 1, or nothing answers: nothing else is sent then). Every
// datagram carries the session id; one received with another id is rejected,
// with a key one with a wrong tag too (both counted). Per sample:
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
  /// key: authenticate every datagram (nullptr: none, for loopback).
  explicit UdpHardware(const Endpoint& endpoint, const AuthKey* key = nullptr);  // throws ConfigError / std::runtime_error
  ~UdpHardware() override;

  /// Handshake; throws ConfigError on a mismatch or no answer within timeout_s.
  BoardInfo hello(std::uint64_t sample_time_ns, double timeout_s) override;
  EncoderReading read_encoder(std::int64_t deadline_ns) noexcept override;
  HardwareStatus write_voltage(double voltage_v) noexcept override;
  /// 0 V and bye, each sent three times (UDP may lose one).
  void bye() noexcept override;
  [[nodiscard]] const LinkCounters& counters() const noexcept override { return counters_; }

 private:
  bool send(Message m) noexcept;
  /// The message of this session in a datagram, counting what is not.
  bool receive(const unsigned char* data, std::size_t size, Message& out) noexcept;
  int fd_ = -1;
  bool has_key_ = false;
  AuthKey key_{};
  std::uint64_t session_id_ = 0;
  std::string text_;
  std::uint32_t sequence_ = 0;  // of the current sample
  std::uint64_t answered_ = 0;  // bit j: sample sequence_ − j was answered
  LinkCounters counters_{};
};

}  // namespace dcservo::rt
