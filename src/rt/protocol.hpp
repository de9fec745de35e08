// src/rt/protocol.hpp — the UDP link between `dcservo rt` and a board
// (docs/hardware.md "UDP protocol", version kProtocolVersion).
//
// Every datagram starts with a 12-byte header: magic "DCSV", version (u16),
// type (u8), reserved (u8), sequence (u32); little-endian, fixed sizes:
//   hello        host→board  + sample_time_ns (u64)                      20 B
//   hello_reply  board→host  + sample_time_ns (u64), counts_per_rev (u32),
//                              voltage_limit_v (f32)                       28 B
//   sample_req   host→board  (sequence k)                                 12 B
//   sample       board→host  + counts (i64), time_ns (i64), faults (u32)  32 B
//   voltage      host→board  + voltage_v (f32), applied until the next    16 B
//   bye          host→board  0 V, end of session                          12 B
// A datagram with another magic, a wrong size or an unknown type is ignored.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>

namespace dcservo::rt {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

inline constexpr std::uint32_t kProtocolMagic = 0x56534344u;  // "DCSV"
inline constexpr std::uint16_t kProtocolVersion = 1;

enum class MessageType : std::uint8_t { hello = 1, hello_reply = 2, sample_request = 3, sample = 4, voltage = 5, bye = 6 };

struct Message {
  std::uint16_t version = kProtocolVersion;
  MessageType type = MessageType::sample_request;
  std::uint32_t sequence = 0;
  std::uint64_t sample_time_ns = 0;    // hello, hello_reply
  std::uint32_t counts_per_rev = 0;    // hello_reply
  float voltage_limit_v = 0;           // hello_reply
  std::int64_t counts = 0;             // sample
  std::int64_t time_ns = 0;            // sample
  std::uint32_t faults = 0;            // sample
  float voltage_v = 0;                 // voltage
};

inline constexpr std::size_t kMaxMessageBytes = 32;

[[nodiscard]] constexpr std::size_t message_size(MessageType t) noexcept {
  switch (t) {
    case MessageType::hello: return 20;
    case MessageType::hello_reply: return 28;
    case MessageType::sample: return 32;
    case MessageType::voltage: return 16;
    case MessageType::sample_request:
    case MessageType::bye: return 12;
  }
  return 0;
}

namespace detail {
template <typename T>
void put(unsigned char*& p, T v) noexcept {
  std::memcpy(p, &v, sizeof v);
  p += sizeof v;
}
template <typename T>
T get(const unsigned char*& p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}
}  // namespace detail

/// Writes m into out (kMaxMessageBytes); returns the datagram size.
inline std::size_t encode(const Message& m, unsigned char* out) noexcept {
  using detail::put;
  unsigned char* p = out;
  put(p, kProtocolMagic);
  put(p, m.version);
  put(p, std::uint8_t(m.type));
  put(p, std::uint8_t(0));
  put(p, m.sequence);
  switch (m.type) {
    case MessageType::hello: put(p, m.sample_time_ns); break;
    case MessageType::hello_reply:
      put(p, m.sample_time_ns);
      put(p, m.counts_per_rev);
      put(p, m.voltage_limit_v);
      break;
    case MessageType::sample:
      put(p, m.counts);
      put(p, m.time_ns);
      put(p, m.faults);
      break;
    case MessageType::voltage: put(p, m.voltage_v); break;
    case MessageType::sample_request:
    case MessageType::bye: break;
  }
  return std::size_t(p - out);
}

/// The message in a datagram, or nothing when it is not one. A hello or
/// hello_reply of another version decodes (so the version can be reported);
/// any other type must carry kProtocolVersion.
inline std::optional<Message> decode(const unsigned char* data, std::size_t size) noexcept {
  using detail::get;
  if (size < 12) return std::nullopt;
  const unsigned char* p = data;
  if (get<std::uint32_t>(p) != kProtocolMagic) return std::nullopt;
  Message m;
  m.version = get<std::uint16_t>(p);
  const auto type = get<std::uint8_t>(p);
  (void)get<std::uint8_t>(p);
  m.sequence = get<std::uint32_t>(p);
  if (type < 1 || type > 6) return std::nullopt;
  m.type = MessageType(type);
  const bool handshake = m.type == MessageType::hello || m.type == MessageType::hello_reply;
  if (!handshake && m.version != kProtocolVersion) return std::nullopt;
  if (handshake && m.version != kProtocolVersion) return size >= 12 ? std::optional<Message>(m) : std::nullopt;
  if (size != message_size(m.type)) return std::nullopt;
  switch (m.type) {
    case MessageType::hello: m.sample_time_ns = get<std::uint64_t>(p); break;
    case MessageType::hello_reply:
      m.sample_time_ns = get<std::uint64_t>(p);
      m.counts_per_rev = get<std::uint32_t>(p);
      m.voltage_limit_v = get<float>(p);
      break;
    case MessageType::sample:
      m.counts = get<std::int64_t>(p);
      m.time_ns = get<std::int64_t>(p);
      m.faults = get<std::uint32_t>(p);
      break;
    case MessageType::voltage: m.voltage_v = get<float>(p); break;
    case MessageType::sample_request:
    case MessageType::bye: break;
  }
  return m;
}

}  // namespace dcservo::rt
