// src/rt/endpoint.hpp — the address of a motor board: `udp://HOST:PORT`
// (HOST an IPv4 address or `localhost`, PORT 1–65535) or
// `serial://DEVICE[?baud=N]` (e.g. serial:///dev/ttyACM0?baud=921600).
// Parsing throws ConfigError naming the endpoint and what is wrong.
// open_serial_device opens a serial endpoint's device only when it is a
// character device (a tty, USB CDC or a pty): anything else is refused
// before it is opened for writing. open_udp_socket gives a udp endpoint's
// datagram socket, connected to it (the host's side) or bound to it (the
// virtual motor's).
#pragma once

#include <cstdint>
#include <string>

namespace dcservo::rt {

struct Endpoint {
  enum class Kind { udp, serial } kind = Kind::udp;
  std::string text;       // as given
  std::string host;       // udp: dotted IPv4
  std::uint16_t port = 0; // udp
  std::string device;     // serial
  int baud = 115200;      // serial
};

/// `what` names the option in messages (e.g. "--hardware").
[[nodiscard]] Endpoint parse_endpoint(const std::string& text, const std::string& what);

/// Whether a udp endpoint's host is a loopback address (127.0.0.0/8).
[[nodiscard]] bool is_loopback(const Endpoint& endpoint) noexcept;

/// The serial endpoint's device opened O_RDWR | O_NOCTTY | O_NONBLOCK |
/// O_CLOEXEC. ConfigError (exit 2) when the path is not a character device
/// (checked with stat before the open, so a regular file, directory, FIFO or
/// socket is never opened for writing, and again with fstat on the open file
/// against a swap in between) or cannot be opened.
[[nodiscard]] int open_serial_device(const Endpoint& endpoint);

/// How a udp endpoint's socket is used: sending to it, or listening on it.
enum class UdpRole { connect, bind };

/// A SOCK_DGRAM | SOCK_CLOEXEC socket connected or bound to the udp endpoint.
/// ConfigError (exit 2) naming `what` (e.g. "--listen") and the endpoint when
/// the address cannot be used (e.g. a port in use); runtime_error when no
/// socket can be made at all.
[[nodiscard]] int open_udp_socket(const Endpoint& endpoint, UdpRole role, const std::string& what);

}  // namespace dcservo::rt
