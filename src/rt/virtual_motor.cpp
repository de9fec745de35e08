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
#include <optional>
#include <random>
#include <stdexcept>

#include "dcservo/dc_motor.hpp"
#include "dcservo/hardware_interface.hpp"
#include "rt/refusal.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "rt/auth_key.hpp"
#include "rt/board_session.hpp"
#include "rt/clock.hpp"
#include "rt/endpoint.hpp"
#include "rt/protocol.hpp"
#include "rt/realtime.hpp"
#include "rt/virtual_plant.hpp"

namespace dcservo::rt {
namespace {

constexpr double kMaxIdleTimeoutS = 86400.0;

struct PendingReply {
  std::int64_t due_ns = 0;
  Message message;
};

class Server {
 public:
  Server(const VirtualMotorOptions& o, const io::Scenario& sc, const Endpoint& listen, const AuthKey* key)
      : o_(o), sc_(sc), ts_ns_(std::int64_t(std::llround(sc.sample_time_s * 1e9))), rng_(o.seed),
        plant_(sc, sc.sample_time_s, ServedDelay::scenario),
        gate_(session_gone_after_ns(ts_ns_)) {
    if (key != nullptr) {
      has_key_ = true;
      key_ = *key;
    }
    fd_ = open_udp_socket(listen, UdpRole::bind, "--listen");
  }
  ~Server() { ::close(fd_); }

  int run() {
    std::int64_t last_packet = now_ns();
    const auto idle_ns = std::int64_t(o_.idle_timeout * 1e9);
    for (;;) {
      const std::int64_t now = now_ns();
      if (session_ && !o_.lockstep) {
        if (have_voltage_ && now - last_voltage_ns_ > kCommandTimeoutNs) voltage_ = 0.0;  // host gone: safe state
        if (now >= next_tick_ + ts_ns_) overruns_ += std::uint64_t((now - next_tick_) / ts_ns_);  // periods caught up
        while (now >= next_tick_) tick();
      }
      flush_replies(now);
      if (now - last_packet > idle_ns) {
        report("no datagram of a session for " + std::to_string(o_.idle_timeout) + " s, stopping");
        return 0;
      }
      std::int64_t wake = now + 100'000'000;
      if (session_ && !o_.lockstep) wake = std::min(wake, next_tick_);
      if (pending_count_ > 0) wake = std::min(wake, pending_[pending_head_].due_ns);
      const std::int64_t left = std::max<std::int64_t>(0, wake - now_ns());
      pollfd p{fd_, POLLIN, 0};
      timespec t{left / 1'000'000'000, left % 1'000'000'000};
      if (::ppoll(&p, 1, &t, nullptr) <= 0) continue;
      unsigned char buffer[128];
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buffer, sizeof buffer, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) continue;
      const Decoded d = decode(buffer, std::size_t(n), has_key_ ? &key_ : nullptr);
      if (d.status == DecodeStatus::bad_tag) {
        ++bad_tag_;
        continue;
      }
      if (d.status == DecodeStatus::other_version && d.message.type == MessageType::hello) {
        answer_other_version(d.message, from);
        continue;
      }
      if (d.status != DecodeStatus::ok) {
        ++ignored_;
        continue;
      }
      const Message& m = d.message;
      const Admission admission = gate_.admit(m, peer_number(from), now_ns());
      if (admission == Admission::reject) continue;
      last_packet = now_ns();
      if (admission == Admission::bind) peer_ = from;
      if (m.type != MessageType::hello && o_.drop > 0 && uniform_(rng_) < o_.drop) {
        ++dropped_;
        continue;
      }
      if (handle(m, admission)) return 0;
    }
  }

 private:
  /// The IPv4 address and port of a sender as one number (BoardSession's peer).
  static std::uint64_t peer_number(const sockaddr_in& a) noexcept {
    return (std::uint64_t(ntohl(a.sin_addr.s_addr)) << 16) | ntohs(a.sin_port);
  }

  Message hello_reply(const Message& hello) const {
    Message r;
    r.type = MessageType::hello_reply;
    r.version = std::uint16_t(o_.protocol_version > 0 ? o_.protocol_version : kProtocolVersion);
    r.sequence = hello.sequence;
    r.session_id = hello.session_id;
    r.sample_time_ns = std::uint64_t(ts_ns_);
    r.counts_per_rev = std::uint32_t(plant_.counts_per_rev());
    r.voltage_limit_v = float(sc_.motor.voltage_limit_v);
    return r;
  }

  /// A hello of another version: without a session, tell its sender which
  /// version this board speaks (the reply's header is the same in every
  /// version); during a session it is refused like any stranger's.
  void answer_other_version(const Message& hello, const sockaddr_in& from) {
    ++other_version_hellos_;
    if (gate_.bound()) return;
    unsigned char buffer[kMaxMessageBytes];
    const std::size_t n = encode(hello_reply(hello), buffer, has_key_ ? &key_ : nullptr);
    ::sendto(fd_, buffer, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&from), sizeof from);
  }

  /// An admitted message; returns true at the end of the session.
  bool handle(const Message& m, Admission admission) {
    switch (m.type) {
      case MessageType::hello: {
        const Message r = hello_reply(m);
        send(r);
        if (admission == Admission::bind && m.sample_time_ns == r.sample_time_ns && r.version == kProtocolVersion)
          start();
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
        // The gap since the last command, as a signed 32-bit difference (positive here), in 64 bits.
        if (have_voltage_) lost_commands_ += std::uint64_t(std::uint32_t(m.sequence - last_voltage_seq_)) - 1;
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
        report("bye after " + std::to_string(plant_.steps()) + " periods");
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
    plant_.start();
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
    if (period > plant_.steps() && period - plant_.steps() < kLockstepMaxJump) {
      while (plant_.steps() < period) tick();
    }
  }

  /// One period of the plant with the held voltage (through the scenario's driver), then the encoder latches.
  void tick() {
    plant_.step(voltage_);
    next_tick_ += ts_ns_;
    latch();
  }
  void latch() {
    counts_ = plant_.latch_counts();
    latched_ns_ = start_ns_ + std::int64_t(plant_.steps()) * ts_ns_;
  }

  void queue(const Message& r) {
    if (o_.delay <= 0) {
      send(r);
      return;
    }
    if (pending_count_ == pending_.size()) {
      ++dropped_;
      return;
    }
    pending_[(pending_head_ + pending_count_) % pending_.size()] = {now_ns() + std::int64_t(o_.delay * 1e9), r};
    ++pending_count_;
  }
  void flush_replies(std::int64_t now) {
    while (pending_count_ > 0 && pending_[pending_head_].due_ns <= now) {
      send(pending_[pending_head_].message);
      pending_head_ = (pending_head_ + 1) % pending_.size();
      --pending_count_;
    }
  }
  void send(Message m) {
    unsigned char buffer[kMaxMessageBytes];
    m.session_id = gate_.session_id();
    const std::size_t n = encode(m, buffer, has_key_ ? &key_ : nullptr);
    ::sendto(fd_, buffer, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
  }
  void report(const std::string& why) const {
    if (o_.quiet) return;
    std::cerr << "virtual-motor: " << why << "; requests " << requests_ << ", commands " << commands_
              << ", dropped " << dropped_ << ", lost commands " << lost_commands_ << ", duplicate "
              << duplicate_commands_ << ", late " << late_commands_ << ", unanswered " << unanswered_
              << ", overruns " << overruns_ << "; rejected_datagrams " << rejected()
              << " (wrong session " << gate_.counters().wrong_session << ", wrong sender " << gate_.counters().wrong_peer
              << ", refused hellos " << gate_.counters().refused_hellos << ", other-version hellos "
              << other_version_hellos_ << ", bad tag " << bad_tag_ << ")" << std::endl;
  }
  /// Everything of the protocol that was not obeyed: other sessions, senders, hellos, wrong tags.
  [[nodiscard]] std::uint64_t rejected() const noexcept {
    return gate_.rejected() + other_version_hellos_ + bad_tag_;
  }

  const VirtualMotorOptions& o_;
  const io::Scenario& sc_;
  std::int64_t ts_ns_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  VirtualPlant plant_;  // the scenario's motor, schedule, driver and encoder, one period per step
  int fd_ = -1;
  bool has_key_ = false;
  AuthKey key_{};
  BoardSession gate_;
  sockaddr_in peer_{};
  bool session_ = false;
  std::int64_t start_ns_ = 0, next_tick_ = 0, latched_ns_ = 0, counts_ = 0;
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
                late_commands_ = 0, unanswered_ = 0, overruns_ = 0, bad_tag_ = 0, other_version_hellos_ = 0;
};

}  // namespace

int run_virtual_motor(const VirtualMotorOptions& o) {
  const io::Scenario sc = io::load_scenario_file(o.scenario_path);
  const Endpoint listen = parse_endpoint(o.listen, "--listen");
  if (listen.kind != Endpoint::Kind::udp) throw refusal("--listen '" + o.listen + "': must be udp://HOST:PORT");
  if (!(o.drop >= 0 && o.drop < 1))
    throw refusal("--drop " + std::to_string(o.drop) + ": allowed range [0, 1)");
  if (!(o.idle_timeout > 0 && o.idle_timeout <= kMaxIdleTimeoutS))
    throw refusal("--idle-timeout " + std::to_string(o.idle_timeout) + ": allowed range (0, " +
                  std::to_string(kMaxIdleTimeoutS) + "] s");
  if (!(o.delay >= 0 && o.delay <= 10)) throw refusal("--delay " + std::to_string(o.delay) + ": allowed range [0, 10] s");
  std::optional<AuthKey> key;
  if (!o.key_file.empty()) key = read_key_file(o.key_file, "--key");
  if (!key && !is_loopback(listen))
    throw refusal("--listen '" + o.listen + "': not a loopback address, and without --key anyone who can reach it "
                  "could drive the motor (give --key FILE, docs/hardware.md \"Keys\")");
  Server server(o, sc, listen, key ? &*key : nullptr);
  const RealtimeSetup rt = enter_realtime(70, o.realtime);
  if (!o.quiet) {
    std::cerr << "virtual-motor: " << sc.name << " on " << o.listen << ", Ts = " << sc.sample_time_s * 1e3
              << " ms, " << sc.counts_per_output_rev() << " counts per output rev, integrator "
              << (DcMotor<double>::is_piecewise_linear(sc.motor) ? "exact-zoh" : "rk4 (smooth Coulomb friction)") << std::endl;
    if (!rt.notice.empty()) std::cerr << "virtual-motor: " << rt.notice << std::endl;
    if (o.lockstep) std::cerr << "virtual-motor: lockstep: one period per sample request, not per Ts" << std::endl;
  }
  return server.run();
}

}  // namespace dcservo::rt
