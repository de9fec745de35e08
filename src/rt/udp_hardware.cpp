#include "rt/udp_hardware.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "rt/endpoint.hpp"
#include "rt/refusal.hpp"
#include "rt/clock.hpp"

namespace dcservo::rt {

UdpHardware::UdpHardware(const Endpoint& endpoint, const AuthKey* key) : text_(endpoint.text) {
  if (key != nullptr) {
    has_key_ = true;
    key_ = *key;
  }
  fd_ = open_udp_socket(endpoint, UdpRole::connect, "--hardware");
}

UdpHardware::~UdpHardware() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpHardware::send(Message m) noexcept {
  unsigned char buffer[kMaxMessageBytes];
  m.session_id = session_id_;
  const std::size_t n = encode(m, buffer, has_key_ ? &key_ : nullptr);
  return ::send(fd_, buffer, n, MSG_DONTWAIT) == ssize_t(n);
}

bool UdpHardware::receive(const unsigned char* data, std::size_t size, Message& out) noexcept {
  const Decoded d = decode(data, size, has_key_ ? &key_ : nullptr);
  if (d.status == DecodeStatus::bad_tag) {
    ++counters_.bad_tag;
    return false;
  }
  if (d.status != DecodeStatus::ok) {
    ++counters_.ignored;
    return false;
  }
  if (d.message.session_id != session_id_) {
    ++counters_.rejected;
    return false;
  }
  out = d.message;
  return true;
}

BoardInfo UdpHardware::hello(std::uint64_t sample_time_ns, double timeout_s) {
  session_id_ = random_session_id();
  Message h;
  h.type = MessageType::hello;
  h.sample_time_ns = sample_time_ns;
  std::uint16_t other_version = 0;  // an unauthenticated hello_reply of another version (with a key)
  const std::int64_t give_up = now_ns() + std::int64_t(timeout_s * 1e9);
  while (now_ns() < give_up) {
    send(h);
    const std::int64_t retry = std::min(give_up, now_ns() + 100'000'000);
    for (;;) {
      const std::int64_t left = retry - now_ns();
      if (left <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, int(left / 1'000'000) + 1) <= 0) continue;
      unsigned char buffer[128];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n < 0) continue;  // ECONNREFUSED: nothing listens yet
      const Decoded d = decode(buffer, std::size_t(n), has_key_ ? &key_ : nullptr);
      if (d.status == DecodeStatus::other_version && d.message.type == MessageType::hello_reply) {
        // Without a key the version is believed (nothing is sent but hellos before the refusal);
        // with a key it cannot be authenticated and only explains a timeout.
        if (!has_key_)
          throw refusal("--hardware '" + text_ + "': the board speaks protocol version " +
                        std::to_string(d.message.version) + ", this dcservo speaks version " +
                        std::to_string(kProtocolVersion) + " (docs/hardware.md)");
        other_version = d.message.version;
        continue;
      }
      Message reply;
      if (!receive(buffer, std::size_t(n), reply) || reply.type != MessageType::hello_reply) continue;
      const Message* m = &reply;
      if (m->sample_time_ns != sample_time_ns)
        throw refusal("--hardware '" + text_ + "': the board runs sample_time_s = " +
                              std::to_string(double(m->sample_time_ns) * 1e-9) + ", the scenario " +
                              std::to_string(double(sample_time_ns) * 1e-9));
      if (m->counts_per_rev < 1 || m->counts_per_rev > kMaxCountsPerRev || !(m->voltage_limit_v > 0) ||
          !std::isfinite(m->voltage_limit_v))
        throw refusal("--hardware '" + text_ + "': the board reports counts_per_rev = " +
                      std::to_string(m->counts_per_rev) + " and voltage limit " +
                      std::to_string(m->voltage_limit_v) + " V (allowed: counts_per_rev 1 to " +
                      std::to_string(kMaxCountsPerRev) + ", a finite voltage limit > 0)");
      return {m->version, m->sample_time_ns, int(m->counts_per_rev), double(m->voltage_limit_v), session_id_};
    }
  }
  std::string why;
  if (other_version != 0)
    why = "; an unauthenticated hello_reply of protocol version " + std::to_string(other_version) +
          " came (this dcservo speaks version " + std::to_string(kProtocolVersion) + ")";
  else if (counters_.bad_tag > 0)
    why = "; " + std::to_string(counters_.bad_tag) + " answers had a wrong tag (another key?)";
  throw refusal("--hardware '" + text_ + "': no board answered the hello within " + std::to_string(timeout_s) +
                " s" + why);
}

EncoderReading UdpHardware::read_encoder(std::int64_t deadline_ns) noexcept {
  ++sequence_;
  answered_ <<= 1;
  Message request;
  request.type = MessageType::sample_request;
  request.sequence = sequence_;
  ++counters_.requests;
  EncoderReading reading;
  reading.status = send(request) ? HardwareStatus::no_answer : HardwareStatus::disconnected;
  for (;;) {
    const std::int64_t left = deadline_ns - now_ns();
    if (left <= 0) break;
    pollfd p{fd_, POLLIN, 0};
    timespec t{left / 1'000'000'000, left % 1'000'000'000};
    if (::ppoll(&p, 1, &t, nullptr) <= 0) continue;
    unsigned char buffer[128];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == ECONNREFUSED) {
        ++counters_.refused;
        reading.status = HardwareStatus::disconnected;
      }
      continue;
    }
    Message answer;
    if (!receive(buffer, std::size_t(n), answer)) continue;
    const Message* m = &answer;
    if (m->type != MessageType::sample) {
      ++counters_.ignored;
      continue;
    }
    const std::uint32_t age = sequence_ - m->sequence;  // 0: this request
    if (age >= 64 || (answered_ >> age) & 1u) {
      ++(age < 64 ? counters_.duplicate : counters_.ignored);
      continue;
    }
    answered_ |= std::uint64_t(1) << age;
    if (age != 0) {
      ++counters_.late;
      continue;
    }
    ++counters_.answers;
    reading.counts = m->counts;
    reading.time_ns = m->time_ns;
    reading.faults = m->faults;
    reading.status = HardwareStatus::ok;
    return reading;
  }
  ++counters_.lost;
  return reading;
}

HardwareStatus UdpHardware::write_voltage(double voltage_v) noexcept {
  Message m;
  m.type = MessageType::voltage;
  m.sequence = sequence_;
  m.voltage_v = float(voltage_v);
  return send(m) ? HardwareStatus::ok : HardwareStatus::disconnected;
}

void UdpHardware::bye() noexcept {
  Message m;
  m.type = MessageType::bye;
  m.sequence = sequence_;
  for (int n = 0; n < 3; ++n) {
    write_voltage(0.0);
    send(m);
  }
}

}  // namespace dcservo::rt
