// src/rt/endpoint.hpp — the address of a motor board: `udp://HOST:PORT`
// (HOST an IPv4 address or `localhost`, PORT 1–65535) or
// `serial://DEVICE[?baud=N]` (e.g. serial:///dev/ttyACM0?baud=921600).
// Parsing throws ConfigError naming the endpoint and what is wrong.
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

}  // namespace dcservo::rt
