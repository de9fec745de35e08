#include "rt/virtual_motor_stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "dcservo/scenario/scenario.hpp"
#include "rt/clock.hpp"
#include "rt/endpoint.hpp"
#include "rt/refusal.hpp"
#include "rt/serial_hardware.hpp"
#include "rt/virtual_plant.hpp"

namespace dcservo::rt {
namespace {

/// The stream's file descriptor: a pty master (serial://) or an accepted TCP connection (tcp://).
struct Stream {
  int fd = -1;
  int listener = -1;
  std::string link;  // serial: the symlink to remove at the end
  ~Stream() {
    if (fd >= 0) ::close(fd);
    if (listener >= 0) ::close(listener);
    if (!link.empty()) ::unlink(link.c_str());
  }
};

void open_pty(Stream& s, const std::string& listen, const std::string& path, bool quiet) {
  s.fd = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (s.fd < 0 || grantpt(s.fd) != 0 || unlockpt(s.fd) != 0)
    throw refusal("--listen '" + listen + "': no pseudo-terminal: " + std::strerror(errno));
  const std::string slave = ptsname(s.fd);
  if (const int fd = ::open(slave.c_str(), O_RDWR | O_NOCTTY); fd >= 0) {  // raw from the start
    termios t{};
    tcgetattr(fd, &t);
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
    ::close(fd);
  }
  ::unlink(path.c_str());
  if (::symlink(slave.c_str(), path.c_str()) != 0)
    throw refusal("--listen '" + listen + "': cannot create the link " + path + ": " + std::strerror(errno));
  s.link = path;
  if (!quiet) std::cerr << "virtual-motor: serial line " << path << " -> " << slave << std::endl;
}

void open_tcp(Stream& s, const std::string& listen, double idle_timeout, bool quiet) {
  const std::string rest = listen.substr(6);
  const auto colon = rest.rfind(':');
  std::string host = colon == std::string::npos ? "" : rest.substr(0, colon);
  if (host == "localhost") host = "127.0.0.1";
  int port = 0;
  const std::string port_text = colon == std::string::npos ? "" : rest.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  if (colon == std::string::npos || ec != std::errc() || end != port_text.data() + port_text.size() || port < 1 ||
      port > 65535 || inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    throw refusal("--listen '" + listen + "': expected tcp://HOST:PORT, HOST an IPv4 address or localhost, PORT 1-65535");
  a.sin_port = htons(std::uint16_t(port));
  s.listener = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(s.listener, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.listener, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(s.listener, 1) != 0) {
    const int e = errno;
    throw refusal("--listen '" + listen + "': " + std::strerror(e) +
                  (e == EADDRINUSE ? " (another process uses this port)" : ""));
  }
  if (host.rfind("127.", 0) != 0)
    std::cerr << "virtual-motor: warning: listening on " << host
              << ", not a loopback address: the protocol has no authentication (docs/hardware.md)" << std::endl;
  if (!quiet) std::cerr << "virtual-motor: listening on " << listen << std::endl;
  pollfd p{s.listener, POLLIN, 0};
  if (::poll(&p, 1, int(idle_timeout * 1000)) <= 0) return;  // nobody came
  s.fd = ::accept4(s.listener, nullptr, nullptr, SOCK_CLOEXEC);
  ::setsockopt(s.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

class LineServer {
 public:
  LineServer(const VirtualMotorOptions& o, const io::Scenario& sc, int fd)
      : o_(o), sc_(sc), fd_(fd), plant_(sc, sc.sample_time_s, ServedDelay::scenario),
        ts_us_(std::llround(sc.sample_time_s * 1e6)) {}

  int run() {
    std::string pending;
    const auto idle_ms = int(o_.idle_timeout * 1000);
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, idle_ms);
      if (r == 0) return stop("no byte for " + std::to_string(o_.idle_timeout) + " s");
      char chunk[512];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) {
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n < 0 && errno == EIO && !seen_) {  // pty: no peer has opened the slave yet
          ::usleep(20000);
          continue;
        }
        return stop("the peer closed the line");
      }
      seen_ = true;
      pending.append(chunk, std::size_t(n));
      for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
        std::string line = pending.substr(0, nl);
        pending.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (handle(line)) return stop("bye after " + std::to_string(plant_.steps()) + " periods");
      }
      if (pending.size() > 256) {
        pending.clear();
        ++ignored_;
      }
    }
  }

 private:
  static bool is_session(const char* s) {
    return std::strlen(s) == 16 && std::strspn(s, "0123456789abcdef") == 16;
  }
  /// Returns true at the end of the session.
  bool handle(const std::string& line) {
    char session[32] = "", extra[8] = "";
    unsigned long long seq = 0;
    int version = 0;
    long long value = 0;
    const char* l = line.c_str();
    const bool bound_line = line.size() > 2 && std::sscanf(l + 2, "%31s", session) == 1 && bound_ && session == session_;
    switch (line.empty() ? '\0' : line[0]) {
      case 'H':
        if (std::sscanf(l, "H %d %31s %lld %7s", &version, session, &value, extra) != 3 || !is_session(session)) break;
        if (version != kSerialProtocolVersion || value != ts_us_) {
          reply_hello(session);
          return false;
        }
        if (!bound_ || session_ != session) {
          if (bound_) {  // lockstep: the plant has no idle clock; the first session keeps the line
            ++ignored_;
            return false;
          }
          bound_ = true;
          session_ = session;
          plant_.start();
          voltage_ = 0.0;
          have_first_ = false;
        }
        reply_hello(session);
        return false;
      case 'S':
        if (!bound_line || std::sscanf(l, "S %31s %llu %7s", session, &seq, extra) != 2) break;
        answer(std::uint32_t(seq));
        return false;
      case 'V':
        if (!bound_line || std::sscanf(l, "V %31s %llu %lld %7s", session, &seq, &value, extra) != 3) break;
        voltage_ = std::clamp(double(value) * 1e-3, -sc_.motor.voltage_limit_v, sc_.motor.voltage_limit_v);
        ++commands_;
        return false;
      case 'B':
        if (!bound_line) break;
        voltage_ = 0.0;
        return true;
      default: break;
    }
    ++ignored_;
    return false;
  }
  void reply_hello(const char* session) {
    char out[96];
    const int n = std::snprintf(out, sizeof out, "H %d %s %lld %d %ld\n", kSerialProtocolVersion, session, ts_us_,
                                plant_.counts_per_rev(), std::lround(sc_.motor.voltage_limit_v * 1000));
    write_all(out, std::size_t(n));
  }
  /// Request n of the session (from its first sequence) → the latch of period n.
  void answer(std::uint32_t seq) {
    if (!have_first_) {
      first_ = seq;
      have_first_ = true;
      counts_ = plant_.latch_counts();
    }
    const std::uint64_t period = std::uint32_t(seq - first_);
    if (period > plant_.steps() && period - plant_.steps() < (1u << 20)) {
      while (plant_.steps() < period) plant_.step(voltage_);
      counts_ = plant_.latch_counts();
    }
    ++requests_;
    char out[128];
    const int n = std::snprintf(out, sizeof out, "E %s %u %lld %lld 0\n", session_.c_str(), unsigned(seq),
                                (long long)counts_, (long long)(plant_.steps()) * ts_us_);
    write_all(out, std::size_t(n));
  }
  void write_all(const char* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w > 0) {
        p += w;
        n -= std::size_t(w);
      } else if (w < 0 && errno != EAGAIN && errno != EINTR) {
        return;
      }
    }
  }
  int stop(const std::string& why) const {
    if (!o_.quiet)
      std::cerr << "virtual-motor: " << why << "; requests " << requests_ << ", commands " << commands_
                << ", ignored " << ignored_ << std::endl;
    return 0;
  }

  const VirtualMotorOptions& o_;
  const io::Scenario& sc_;
  int fd_;
  VirtualPlant plant_;
  long long ts_us_;
  bool seen_ = false, bound_ = false, have_first_ = false;
  std::string session_;
  std::uint32_t first_ = 0;
  std::int64_t counts_ = 0;
  double voltage_ = 0.0;
  std::uint64_t requests_ = 0, commands_ = 0, ignored_ = 0;
};

}  // namespace

bool is_stream_listen(const std::string& listen) noexcept {
  return listen.rfind("serial://", 0) == 0 || listen.rfind("tcp://", 0) == 0;
}

int run_virtual_motor_stream(const VirtualMotorOptions& o) {
  const io::Scenario sc = io::load_scenario_file(o.scenario_path);
  if (!o.lockstep)
    throw refusal("--listen '" + o.listen + "': serial:// and tcp:// serve the plant in lockstep only (add --lockstep)");
  Stream s;
  if (o.listen.rfind("serial://", 0) == 0) {
    const Endpoint e = parse_endpoint(o.listen, "--listen");
    open_pty(s, o.listen, e.device, o.quiet);
  } else {
    open_tcp(s, o.listen, o.idle_timeout, o.quiet);
    if (s.fd < 0) {
      if (!o.quiet) std::cerr << "virtual-motor: nobody connected within " << o.idle_timeout << " s" << std::endl;
      return 0;
    }
  }
  if (!o.quiet)
    std::cerr << "virtual-motor: " << sc.name << ", Ts = " << sc.sample_time_s * 1e3 << " ms, "
              << sc.counts_per_output_rev() << " counts per output rev, serial protocol " << kSerialProtocolVersion
              << ", lockstep" << std::endl;
  LineServer server(o, sc, s.fd);
  return server.run();
}

}  // namespace dcservo::rt
