// src/rt/board_session.hpp — the board's side of a session (docs/hardware.md
// "Sessions"): which datagrams a board obeys.
//
// The first valid hello binds the session to its session id (never 0) and
// its sender (an opaque peer number: e.g. IPv4 address and port). Then a
// datagram is admitted only with that id from that peer; a repeated hello
// with the id from the peer is answered again (without restarting anything).
// A hello with another id, or from another peer, is refused while the bound
// peer is alive; once no admitted datagram came for `gone_after_ns`
// (max(50 ms, 25·Ts)) it binds a new session. A bye ends the session.
// Everything refused is counted. noexcept, no allocation, time passed in.
#pragma once

#include <algorithm>
#include <cstdint>

#include "rt/protocol.hpp"

namespace dcservo::rt {

enum class Admission : std::uint8_t {
  bind,          // a hello that starts a new session: answer it, start the plant
  repeat_hello,  // the session's hello again: answer it again
  accept,        // a datagram of the session
  reject         // not of the session: ignore it (counted)
};

struct SessionCounters {
  std::uint64_t wrong_session = 0;  // a datagram with another session id (or none bound)
  std::uint64_t wrong_peer = 0;     // the session's id from another sender
  std::uint64_t refused_hellos = 0; // a hello with another id or sender while the peer is alive
};

/// The period after which a silent peer is gone: max(50 ms, 25·Ts).
[[nodiscard]] constexpr std::int64_t session_gone_after_ns(std::int64_t sample_time_ns) noexcept {
  return std::max<std::int64_t>(50'000'000, 25 * sample_time_ns);
}

class BoardSession {
 public:
  explicit BoardSession(std::int64_t gone_after_ns) noexcept : gone_after_ns_(gone_after_ns) {}

  /// What to do with a decoded message of this protocol version from peer at now_ns.
  Admission admit(const Message& m, std::uint64_t peer, std::int64_t now_ns) noexcept {
    if (m.type == MessageType::hello) {
      if (m.session_id == 0) return refuse_hello();
      if (bound_ && m.session_id == id_ && peer == peer_) {
        last_ns_ = now_ns;
        return Admission::repeat_hello;
      }
      if (bound_ && now_ns - last_ns_ <= gone_after_ns_) return refuse_hello();
      bound_ = true;
      id_ = m.session_id;
      peer_ = peer;
      last_ns_ = now_ns;
      return Admission::bind;
    }
    if (!bound_ || m.session_id != id_) {
      ++counters_.wrong_session;
      return Admission::reject;
    }
    if (peer != peer_) {
      ++counters_.wrong_peer;
      return Admission::reject;
    }
    last_ns_ = now_ns;
    if (m.type == MessageType::bye) bound_ = false;
    return Admission::accept;
  }

  [[nodiscard]] bool bound() const noexcept { return bound_; }
  [[nodiscard]] std::uint64_t session_id() const noexcept { return id_; }
  [[nodiscard]] std::uint64_t peer() const noexcept { return peer_; }
  [[nodiscard]] const SessionCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint64_t rejected() const noexcept {
    return counters_.wrong_session + counters_.wrong_peer + counters_.refused_hellos;
  }

 private:
  Admission refuse_hello() noexcept {
    ++counters_.refused_hellos;
    return Admission::reject;
  }
  std::int64_t gone_after_ns_;
  bool bound_ = false;
  std::uint64_t id_ = 0, peer_ = 0;
  std::int64_t last_ns_ = 0;
  SessionCounters counters_{};
};

}  // namespace dcservo::rt
