#include "rt/endpoint.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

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

bool is_loopback(const Endpoint& endpoint) noexcept {
  in_addr a{};
  if (endpoint.kind != Endpoint::Kind::udp || inet_pton(AF_INET, endpoint.host.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

namespace {
[[noreturn]] void refuse_device(const Endpoint& e, const struct stat& st) {
  const char* kind = S_ISREG(st.st_mode) ? "a regular file" : S_ISDIR(st.st_mode) ? "a directory"
                     : S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket"
                     : S_ISBLK(st.st_mode) ? "a block device" : "not a character device";
  throw refusal("--hardware '" + e.text + "': " + e.device + " is " + kind +
                ", not a serial device (a serial endpoint must be a character device: a tty, USB CDC or a pty)");
}
}  // namespace

int open_serial_device(const Endpoint& e) {
  struct stat st{};
  if (::stat(e.device.c_str(), &st) != 0) throw refusal("--hardware '" + e.text + "': " + std::strerror(errno));
  if (!S_ISCHR(st.st_mode)) refuse_device(e, st);
  const int fd = ::open(e.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw refusal("--hardware '" + e.text + "': " + std::strerror(errno));
  struct stat opened{};
  if (::fstat(fd, &opened) != 0 || !S_ISCHR(opened.st_mode)) {
    ::close(fd);
    refuse_device(e, opened);
  }
  return fd;
}

int open_udp_socket(const Endpoint& e, UdpRole role, const std::string& what) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  inet_pton(AF_INET, e.host.c_str(), &a.sin_addr);
  const auto* address = reinterpret_cast<const sockaddr*>(&a);
  if ((role == UdpRole::bind ? ::bind(fd, address, sizeof a) : ::connect(fd, address, sizeof a)) != 0) {
    const int error = errno;
    ::close(fd);
    throw refusal(what + " '" + e.text + "': " + std::strerror(error) +
                  (error == EADDRINUSE ? " (another process uses this port)" : ""));
  }
  return fd;
}

}  // namespace dcservo::rt
