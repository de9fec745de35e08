// src/rt/protocol.hpp — the UDP link between `dcservo rt` and a board
// (docs/hardware.md "UDP protocol", version kProtocolVersion = 2).
//
// Every datagram: a 12-byte header — magic "DCSV" (u32), version (u16),
// type (u8), reserved (u8), sequence (u32) — then the session id (u64), then
// the payload of its type; little-endian, fixed sizes:
//   hello        host→board  + sample_time_ns (u64)                      28 B
//   hello_reply  board→host  + sample_time_ns (u64), counts_per_rev (u32),
//                              voltage_limit_v (f32)                       36 B
//   sample_req   host→board  (sequence k)                                 20 B
//   sample       board→host  + counts (i64), time_ns (i64), faults (u32)  40 B
//   voltage      host→board  + voltage_v (f32), applied until the next    24 B
//   bye          host→board  0 V, end of session                          20 B
// With a key (auth_key.hpp) a 32-byte tag follows: HMAC-SHA-512-256 of every
// byte before it (libsodium crypto_auth). decode() tells a datagram that is
// not one (another magic, a wrong size, an unknown type) from one whose tag
// is wrong; a hello or hello_reply of another version decodes its header
// only (the header layout of those two never changes), without a tag check.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

#include "rt/auth_key.hpp"

namespace dcservo::rt {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

inline constexpr std::uint32_t kProtocolMagic = 0x56534344u;  // "DCSV"
inline constexpr std::uint16_t kProtocolVersion = 2;
inline constexpr std::size_t kHeaderBytes = 12;
inline constexpr std::size_t kSessionBytes = 8;

enum class MessageType : std::uint8_t { hello = 1, hello_reply = 2, sample_request = 3, sample = 4, voltage = 5, bye = 6 };

struct Message {
  std::uint16_t version = kProtocolVersion;
  MessageType type = MessageType::sample_request;
  std::uint32_t sequence = 0;
  std::uint64_t session_id = 0;        // every message (the host's random id, never 0)
  std::uint64_t sample_time_ns = 0;    // hello, hello_reply
  std::uint32_t counts_per_rev = 0;    // hello_reply
  float voltage_limit_v = 0;           // hello_reply
  std::int64_t counts = 0;             // sample
  std::int64_t time_ns = 0;            // sample
  std::uint32_t faults = 0;            // sample
  float voltage_v = 0;                 // voltage
};

/// The largest datagram: a sample with its tag.
inline constexpr std::size_t kMaxMessageBytes = 40 + kAuthTagBytes;

/// Size of a message of type t without a tag.
[[nodiscard]] constexpr std::size_t message_size(MessageType t) noexcept {
  switch (t) {
    case MessageType::hello: return 28;
    case MessageType::hello_reply: return 36;
    case MessageType::sample: return 40;
    case MessageType::voltage: return 24;
    case MessageType::sample_request:
    case MessageType::bye: return 20;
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

/// Writes m into out (kMaxMessageBytes), with its tag when key is given;
/// returns the datagram size.
inline std::size_t encode(const Message& m, unsigned char* out, const AuthKey* key = nullptr) noexcept {
  using detail::put;
  unsigned char* p = out;
  put(p, kProtocolMagic);
  put(p, m.version);
  put(p, std::uint8_t(m.type));
  put(p, std::uint8_t(0));
  put(p, m.sequence);
  put(p, m.session_id);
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
  if (key != nullptr) {
    auth_tag(out, std::size_t(p - out), *key, p);
    p += kAuthTagBytes;
  }
  return std::size_t(p - out);
}

/// ok: a message of this version (tag verified when a key is given);
/// other_version: a hello or hello_reply of another version (header fields
/// only, not authenticated); bad_tag: the right size and header, a wrong tag;
/// malformed: not a datagram of this protocol (or of its size with/without a tag).
enum class DecodeStatus : std::uint8_t { ok, other_version, bad_tag, malformed };

struct Decoded {
  DecodeStatus status = DecodeStatus::malformed;
  Message message{};
};

/// The message in a datagram. Expects a tag exactly when key is given.
inline Decoded decode(const unsigned char* data, std::size_t size, const AuthKey* key = nullptr) noexcept {
  using detail::get;
  Decoded d;
  if (size < kHeaderBytes) return d;
  const unsigned char* p = data;
  if (get<std::uint32_t>(p) != kProtocolMagic) return d;
  Message& m = d.message;
  m.version = get<std::uint16_t>(p);
  const auto type = get<std::uint8_t>(p);
  (void)get<std::uint8_t>(p);
  m.sequence = get<std::uint32_t>(p);
  if (type < 1 || type > 6) return d;
  m.type = MessageType(type);
  const bool handshake = m.type == MessageType::hello || m.type == MessageType::hello_reply;
  if (m.version != kProtocolVersion) {
    if (handshake) d.status = DecodeStatus::other_version;
    return d;
  }
  const std::size_t body = message_size(m.type);
  if (size != body + (key != nullptr ? kAuthTagBytes : 0)) return d;
  if (key != nullptr && !auth_verify(data, body, *key, data + body)) {
    d.status = DecodeStatus::bad_tag;
    return d;
  }
  m.session_id = get<std::uint64_t>(p);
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
  d.status = DecodeStatus::ok;
  return d;
}

}  // namespace dcservo::rt
