#include "rt/endpoint.hpp"

#include <arpa/inet.h>

#include <charconv>

#include "rt/refusal.hpp"

namespace dcservo::rt {
namespace {

[[noreturn]] void refuse(const std::string& what, const std::string& text, const std::string& why) {
  throw refusal(what + " '" + text + "': " + why +
                        " (expected udp://HOST:PORT, HOST an IPv4 address or localhost, PORT 1-65535, "
                        "or serial://DEVICE[?baud=N])");
}

int parse_int(const std::string& s, long lo, long hi) {
  long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi) return -1;
  return int(v);
}

}  // namespace

Endpoint parse_endpoint(const std::string& text, const std::string& what) {
  Endpoint e;
  e.text = text;
  if (text.rfind("udp://", 0) == 0) {
    const std::string rest = text.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) refuse(what, text, "no port");
    e.host = rest.substr(0, colon);
    if (e.host == "localhost") e.host = "127.0.0.1";
    in_addr a{};
    if (inet_pton(AF_INET, e.host.c_str(), &a) != 1) refuse(what, text, "host is not an IPv4 address");
    const int port = parse_int(rest.substr(colon + 1), 1, 65535);
    if (port < 0) refuse(what, text, "port is not an integer in 1-65535");
    e.port = std::uint16_t(port);
    return e;
  }
  if (text.rfind("serial://", 0) == 0) {
    e.kind = Endpoint::Kind::serial;
    std::string rest = text.substr(9);
    if (const auto q = rest.find('?'); q != std::string::npos) {
      const std::string query = rest.substr(q + 1);
      rest = rest.substr(0, q);
      if (query.rfind("baud=", 0) != 0) refuse(what, text, "the only query is baud=N");
      e.baud = parse_int(query.substr(5), 1, 4'000'000);
      if (e.baud < 0) refuse(what, text, "baud is not an integer in 1-4000000");
    }
    if (rest.empty() || rest[0] != '/') refuse(what, text, "the device is not an absolute path");
    e.device = rest;
    return e;
  }
  refuse(what, text, "unknown scheme");
}

}  // namespace dcservo::rt
