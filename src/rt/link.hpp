// src/rt/link.hpp — a HardwareInterface reached over a link (UDP or serial
// line, docs/hardware.md): the handshake, the end of a session, and the
// counters of what the link lost. open_link picks the transport from the
// endpoint's scheme.
#pragma once

#include <cstdint>
#include <memory>

#include "dcservo/hardware_interface.hpp"
#include "rt/endpoint.hpp"

namespace dcservo::rt {

/// lost: requests without an answer by their deadline (late answers
/// included); late: answers to an earlier request; duplicate: a second
/// answer to one request; refused: the peer's port was closed (ICMP).
struct LinkCounters {
  std::uint64_t requests = 0, answers = 0, lost = 0, late = 0, duplicate = 0, refused = 0, ignored = 0;
};

struct BoardInfo {
  std::uint16_t version = 0;
  std::uint64_t sample_time_ns = 0;
  int counts_per_rev = 0;
  double voltage_limit_v = 0;
};

class Link : public HardwareInterface<double> {
 public:
  Link() = default;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  virtual ~Link() = default;
  /// Version and sample-time handshake; throws ConfigError on a mismatch or no answer.
  virtual BoardInfo hello(std::uint64_t sample_time_ns, double timeout_s) = 0;
  /// 0 V and end of session.
  virtual void bye() noexcept = 0;
  [[nodiscard]] virtual const LinkCounters& counters() const noexcept = 0;
};

/// UdpHardware or SerialHardware for the endpoint; throws ConfigError.
[[nodiscard]] std::unique_ptr<Link> open_link(const Endpoint& endpoint);

}  // namespace dcservo::rt
