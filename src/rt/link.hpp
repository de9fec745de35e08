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
/// answer to one request; refused: the peer's port was closed (ICMP);
/// ignored: datagrams that are not of the protocol; rejected: of the protocol
/// but of another session; bad_tag: authentication failed (UDP with a key).
struct LinkCounters {
  std::uint64_t requests = 0, answers = 0, lost = 0, late = 0, duplicate = 0, refused = 0, ignored = 0;
  std::uint64_t rejected = 0, bad_tag = 0;
};

struct BoardInfo {
  std::uint16_t version = 0;
  std::uint64_t sample_time_ns = 0;
  int counts_per_rev = 0;
  double voltage_limit_v = 0;
  std::uint64_t session_id = 0;  // the host's random id of this session (0: the link has none)
};

class Link : public HardwareInterface<double> {
 public:
  Link() = default;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  virtual ~Link() = default;
  /// Version and sample-time handshake; picks the session id; throws
  /// ConfigError on a mismatch, no answer or a board's counts_per_rev outside
  /// 1 to 2^31 − 1.
  virtual BoardInfo hello(std::uint64_t sample_time_ns, double timeout_s) = 0;
  /// 0 V and end of session.
  virtual void bye() noexcept = 0;
  [[nodiscard]] virtual const LinkCounters& counters() const noexcept = 0;
};

struct AuthKey;

/// UdpHardware or SerialHardware for the endpoint; throws ConfigError. A key
/// authenticates every UDP datagram (auth_key.hpp); the serial link has none.
[[nodiscard]] std::unique_ptr<Link> open_link(const Endpoint& endpoint, const AuthKey* key = nullptr);

/// The largest counts_per_rev a board may report (it must fit a positive int).
inline constexpr std::uint64_t kMaxCountsPerRev = 2147483647u;

}  // namespace dcservo::rt
