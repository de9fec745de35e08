#include "rt/virtual_motor.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <iostream>
#include <random>
#include <stdexcept>

#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/hardware_interface.hpp"
#include "rt/refusal.hpp"
#include "dcservo/io/scenario.hpp"
#include "rt/clock.hpp"
#include "rt/endpoint.hpp"
#include "rt/protocol.hpp"
#include "rt/realtime.hpp"

namespace dcservo::rt {
namespace {

struct PendingReply {
  std::int64_t due_ns = 0;
  Message message;
};

class Server {
 public:
  Server(const VirtualMotorOptions& o, const io::Scenario& sc, const Endpoint& listen)
      : o_(o), sc_(sc), ts_ns_(std::int64_t(std::llround(sc.sample_time_s * 1e9))), rng_(o.seed),
        motor_(sc.motor, sc.substeps, Integrator::exact_zoh), encoder_(sc.sensor.encoder) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(listen.port);
    inet_pton(AF_INET, listen.host.c_str(), &a.sin_addr);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd_);
      throw refusal("--listen '" + listen.text + "': " + std::strerror(e) +
                            (e == EADDRINUSE ? " (another process uses this port)" : ""));
    }
    motor_.prepare(sc.sample_time_s);
  }
  ~Server() { ::close(fd_); }

  int run() {
    std::int64_t last_packet = now_ns();
    const auto idle_ns = std::int64_t(o_.idle_timeout_s * 1e9);
    for (;;) {
      const std::int64_t now = now_ns();
      if (session_ && !o_.lockstep) {
        if (have_voltage_ && now - last_voltage_ns_ > kCommandTimeoutNs) voltage_ = 0.0;  // host gone: safe state
        if (now >= next_tick_ + ts_ns_) overruns_ += std::uint64_t((now - next_tick_) / ts_ns_);  // periods caught up
        while (now >= next_tick_) tick();
      }
      flush_replies(now);
      if (now - last_packet > idle_ns) {
        report("no datagram for " + std::to_string(o_.idle_timeout_s) + " s, stopping");
        return 0;
      }
      std::int64_t wake = now + 100'000'000;
      if (session_ && !o_.lockstep) wake = std::min(wake, next_tick_);
      if (pending_count_ > 0) wake = std::min(wake, pending_[pending_head_].due_ns);
      const std::int64_t left = std::max<std::int64_t>(0, wake - now_ns());
      pollfd p{fd_, POLLIN, 0};
      timespec t{left / 1'000'000'000, left % 1'000'000'000};
      if (::ppoll(&p, 1, &t, nullptr) <= 0) continue;
      unsigned char buffer[64];
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buffer, sizeof buffer, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) continue;
      last_packet = now_ns();
      const auto m = decode(buffer, std::size_t(n));
      if (!m) {
        ++ignored_;
        continue;
      }
      if (m->type != MessageType::hello && o_.drop_fraction > 0 && uniform_(rng_) < o_.drop_fraction) {
        ++dropped_;
        continue;
      }
      if (handle(*m, from)) return 0;
    }
  }

 private:
  /// Returns true at the end of the session.
  bool handle(const Message& m, const sockaddr_in& from) {
    switch (m.type) {
      case MessageType::hello: {
        Message r;
        r.type = MessageType::hello_reply;
        r.version = std::uint16_t(o_.protocol_version > 0 ? o_.protocol_version : kProtocolVersion);
        r.sequence = m.sequence;
        r.sample_time_ns = std::uint64_t(ts_ns_);
        r.counts_per_rev = std::uint32_t(sc_.sensor.encoder.counts_per_rev);
        r.voltage_limit_v = float(sc_.motor.voltage_limit_v);
        peer_ = from;
        send(r);
        if (m.version == r.version && m.sample_time_ns == r.sample_time_ns) start();
        return false;
      }
      case MessageType::sample_request: {
        if (!session_) return false;
        ++requests_;
        if (o_.die_after >= 0 && requests_ > o_.die_after) {
          std::cerr << "virtual-motor: dying after " << o_.die_after << " requests (--die-after)" << std::endl;
          ::raise(SIGKILL);
        }
        if (o_.stop_after >= 0 && requests_ > o_.stop_after) {
          ++unanswered_;
          return false;
        }
        if (o_.lockstep) advance_to_request(m.sequence);
        Message r;
        r.type = MessageType::sample;
        r.sequence = m.sequence;
        r.counts = counts_;
        r.time_ns = latched_ns_;
        r.faults = (o_.fault_after >= 0 && requests_ > o_.fault_after) ? kHardwareFaultDriver : kHardwareFaultNone;
        queue(r);
        return false;
      }
      case MessageType::voltage: {
        if (!session_) return false;
        if (have_voltage_ && m.sequence == last_voltage_seq_) {
          ++duplicate_commands_;
          return false;
        }
        if (have_voltage_ && std::int32_t(m.sequence - last_voltage_seq_) < 0) {
          ++late_commands_;
          return false;
        }
        if (have_voltage_ && m.sequence > last_voltage_seq_ + 1) lost_commands_ += m.sequence - last_voltage_seq_ - 1;
        last_voltage_seq_ = m.sequence;
        last_voltage_ns_ = now_ns();
        have_voltage_ = true;
        ++commands_;
        const double limit = sc_.motor.voltage_limit_v;
        voltage_ = std::isfinite(m.voltage_v) ? std::clamp(double(m.voltage_v), -limit, limit) : 0.0;
        return false;
      }
      case MessageType::bye:
        if (!session_) return false;
        voltage_ = 0.0;
        report("bye after " + std::to_string(ticks_) + " periods");
        return true;
      case MessageType::hello_reply:
      case MessageType::sample:
        ++ignored_;
        return false;
    }
    return false;
  }

  void start() {
    session_ = true;
    motor_.set_parameters(sc_.motor);
    motor_.reset();
    encoder_.reset();
    next_change_ = 0;
    ticks_ = 0;
    voltage_ = 0.0;
    have_voltage_ = false;
    have_first_request_ = false;
    start_ns_ = now_ns();
    latch();
    next_tick_ = start_ns_ + ts_ns_;
  }

  /// Lockstep: request n of the session (its first is n = 0) is answered with
  /// the latch of period n, the plant advanced with the voltage held since the
  /// previous request. Earlier or repeated sequences are answered with the
  /// latest latch.
  void advance_to_request(std::uint32_t sequence) {
    if (!have_first_request_) {
      first_request_ = sequence;
      have_first_request_ = true;
    }
    const std::uint64_t period = std::uint32_t(sequence - first_request_);
    if (period > ticks_ && period - ticks_ < kLockstepMaxJump) {
      while (ticks_ < period) tick();
    }
  }

  /// One period of the plant with the held voltage, then the encoder latches.
  void tick() {
    motor_.step(voltage_, sc_.sample_time_s);
    ++ticks_;
    const double t = double(ticks_) * sc_.sample_time_s;
    while (next_change_ < sc_.schedule.size() && sc_.schedule[next_change_].at_s <= t + 1e-9 * sc_.sample_time_s)
      motor_.set_parameters(sc_.schedule[next_change_++].parameters);
    next_tick_ += ts_ns_;
    latch();
  }
  void latch() {
    const double angle = encoder_.sample(motor_.state(), sc_.sample_time_s).angle_rad;
    counts_ = std::int64_t(std::llround(angle / encoder_.count_size_rad()));
    latched_ns_ = start_ns_ + std::int64_t(ticks_) * ts_ns_;
  }

  void queue(const Message& r) {
    if (o_.delay_s <= 0) {
      send(r);
      return;
    }
    if (pending_count_ == pending_.size()) {
      ++dropped_;
      return;
    }
    pending_[(pending_head_ + pending_count_) % pending_.size()] = {now_ns() + std::int64_t(o_.delay_s * 1e9), r};
    ++pending_count_;
  }
  void flush_replies(std::int64_t now) {
    while (pending_count_ > 0 && pending_[pending_head_].due_ns <= now) {
      send(pending_[pending_head_].message);
      pending_head_ = (pending_head_ + 1) % pending_.size();
      --pending_count_;
    }
  }
  void send(const Message& m) {
    unsigned char buffer[kMaxMessageBytes];
    const std::size_t n = encode(m, buffer);
    ::sendto(fd_, buffer, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
  }
  void report(const std::string& why) const {
    if (o_.quiet) return;
    std::cerr << "virtual-motor: " << why << "; requests " << requests_ << ", commands " << commands_
              << ", dropped " << dropped_ << ", lost commands " << lost_commands_ << ", duplicate "
              << duplicate_commands_ << ", late " << late_commands_ << ", unanswered " << unanswered_
              << ", overruns " << overruns_ << std::endl;
  }

  const VirtualMotorOptions& o_;
  const io::Scenario& sc_;
  std::int64_t ts_ns_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  DcMotor<double> motor_;
  EncoderSensor<double> encoder_;
  int fd_ = -1;
  sockaddr_in peer_{};
  bool session_ = false;
  std::int64_t start_ns_ = 0, next_tick_ = 0, latched_ns_ = 0, counts_ = 0;
  std::uint64_t ticks_ = 0;
  std::size_t next_change_ = 0;
  double voltage_ = 0.0;
  bool have_voltage_ = false;
  bool have_first_request_ = false;
  std::uint32_t first_request_ = 0;
  /// A jump of more periods than this is a stray sequence, not a gap.
  static constexpr std::uint64_t kLockstepMaxJump = 1u << 20;
  std::uint32_t last_voltage_seq_ = 0;
  std::int64_t last_voltage_ns_ = 0;
  static constexpr std::int64_t kCommandTimeoutNs = 50'000'000;
  std::array<PendingReply, 256> pending_{};
  std::size_t pending_head_ = 0, pending_count_ = 0;
  long long requests_ = 0;
  std::uint64_t commands_ = 0, dropped_ = 0, ignored_ = 0, lost_commands_ = 0, duplicate_commands_ = 0,
                late_commands_ = 0, unanswered_ = 0, overruns_ = 0;
};

}  // namespace

int run_virtual_motor(const VirtualMotorOptions& o) {
  const io::Scenario sc = io::load_scenario_file(o.scenario_path);
  const Endpoint listen = parse_endpoint(o.listen, "--listen");
  if (listen.kind != Endpoint::Kind::udp) throw refusal("--listen '" + o.listen + "': must be udp://HOST:PORT");
  if (!(o.drop_fraction >= 0 && o.drop_fraction < 1))
    throw refusal("--drop " + std::to_string(o.drop_fraction) + ": allowed range [0, 1)");
  Server server(o, sc, listen);
  const RealtimeSetup rt = enter_realtime(70, o.realtime);
  if (!o.quiet) {
    std::cerr << "virtual-motor: " << sc.name << " on " << o.listen << ", Ts = " << sc.sample_time_s * 1e3
              << " ms, " << sc.sensor.encoder.counts_per_rev << " counts/rev, integrator "
              << (DcMotor<double>::is_piecewise_linear(sc.motor) ? "exact-zoh" : "rk4 (smooth Coulomb friction)") << std::endl;
    if (!rt.notice.empty()) std::cerr << "virtual-motor: " << rt.notice << std::endl;
    if (o.lockstep) std::cerr << "virtual-motor: lockstep: one period per sample request, not per Ts" << std::endl;
  }
  if (listen.host.rfind("127.", 0) != 0)  // a notice even with --quiet: it is about who can drive the motor
    std::cerr << "virtual-motor: warning: listening on " << listen.host
              << ", not a loopback address: the protocol has no authentication (docs/hardware.md)" << std::endl;
  return server.run();
}

}  // namespace dcservo::rt
