// The UDP wire format, version 2 (src/rt/protocol.hpp, docs/hardware.md):
// the sizes of every message, round trips with the session id, and the MAC
// construction against the test vector of docs/hardware.md, which was
// computed independently as the first 32 bytes of HMAC-SHA-512 (Python's
// hmac module) — so a board may implement it with any HMAC-SHA-512.
#include <gtest/gtest.h>

#include <sodium.h>

#include <cstdio>
#include <string>

#include "rt/protocol.hpp"

namespace {

using namespace dcservo::rt;

std::string hex(const unsigned char* p, std::size_t n) {
  std::string s;
  char b[3];
  for (std::size_t k = 0; k < n; ++k) {
    std::snprintf(b, sizeof b, "%02x", p[k]);
    s += b;
  }
  return s;
}

AuthKey test_key() {
  AuthKey k;
  for (std::size_t n = 0; n < k.bytes.size(); ++n) k.bytes[n] = static_cast<unsigned char>(n);  // 00 01 … 1f
  return k;
}

Message voltage_message() {
  Message m;
  m.type = MessageType::voltage;
  m.sequence = 7;
  m.session_id = 0x0123456789abcdefULL;
  m.voltage_v = 1.5f;
  return m;
}

TEST(Protocol, SizesAreTheHeaderTheSessionAndThePayload) {
  const std::pair<MessageType, std::size_t> sizes[] = {{MessageType::hello, 28},        {MessageType::hello_reply, 36},
                                                       {MessageType::sample_request, 20}, {MessageType::sample, 40},
                                                       {MessageType::voltage, 24},       {MessageType::bye, 20}};
  const AuthKey key = test_key();
  for (const auto& [type, size] : sizes) {
    Message m;
    m.type = type;
    unsigned char buffer[kMaxMessageBytes];
    EXPECT_EQ(encode(m, buffer), size) << int(type);
    EXPECT_EQ(message_size(type), size);
    EXPECT_EQ(encode(m, buffer, &key), size + 32) << int(type);
  }
}

TEST(Protocol, EveryTypeRoundTripsWithItsSession) {
  Message m;
  m.type = MessageType::sample;
  m.sequence = 0xfffffff0u;
  m.session_id = 0xfedcba9876543210ULL;
  m.counts = -(std::int64_t(1) << 40);
  m.time_ns = 123456789012345;
  m.faults = 9;
  const AuthKey key = test_key();
  for (const AuthKey* k : {static_cast<const AuthKey*>(nullptr), &key}) {
    unsigned char buffer[kMaxMessageBytes];
    const std::size_t n = encode(m, buffer, k);
    const Decoded d = decode(buffer, n, k);
    ASSERT_EQ(d.status, DecodeStatus::ok);
    EXPECT_EQ(d.message.session_id, m.session_id);
    EXPECT_EQ(d.message.sequence, m.sequence);
    EXPECT_EQ(d.message.counts, m.counts);
    EXPECT_EQ(d.message.time_ns, m.time_ns);
    EXPECT_EQ(d.message.faults, m.faults);
    // The session id sits right after the 12-byte header.
    std::uint64_t at12 = 0;
    std::memcpy(&at12, buffer + 12, 8);
    EXPECT_EQ(at12, m.session_id);
  }
  Message h;
  h.type = MessageType::hello_reply;
  h.session_id = 42;
  h.sample_time_ns = 1'000'000;
  h.counts_per_rev = 2048;
  h.voltage_limit_v = 5;
  unsigned char buffer[kMaxMessageBytes];
  const Decoded d = decode(buffer, encode(h, buffer));
  ASSERT_EQ(d.status, DecodeStatus::ok);
  EXPECT_EQ(d.message.session_id, 42u);
  EXPECT_EQ(d.message.sample_time_ns, 1'000'000u);
  EXPECT_EQ(d.message.counts_per_rev, 2048u);
  EXPECT_EQ(d.message.voltage_limit_v, 5.0f);
}

// docs/hardware.md "MAC test vector".
TEST(Protocol, MacMatchesTheDocumentedTestVector) {
  const AuthKey key = test_key();
  unsigned char buffer[kMaxMessageBytes];
  const std::size_t n = encode(voltage_message(), buffer, &key);
  ASSERT_EQ(n, 24u + 32u);
  EXPECT_EQ(hex(buffer, 24), "444353560200050007000000efcdab89674523010000c03f");
  EXPECT_EQ(hex(buffer + 24, 32), "487bb5c0568414041f5a0df25996cd00ad1a9f4bec9a5d799213040c4525a9be");
  // HMAC-SHA-512-256 is HMAC-SHA-512 cut to 32 bytes (libsodium's own HMAC-SHA-512 agrees).
  unsigned char full[crypto_auth_hmacsha512_BYTES];
  crypto_auth_hmacsha512(full, buffer, 24, key.bytes.data());
  EXPECT_EQ(hex(full, 32), hex(buffer + 24, 32));
}

TEST(Protocol, AnyChangedByteOrAnotherKeyFailsTheTag) {
  const AuthKey key = test_key();
  AuthKey other = key;
  other.bytes[31] ^= 1;
  unsigned char buffer[kMaxMessageBytes];
  const std::size_t n = encode(voltage_message(), buffer, &key);
  EXPECT_EQ(decode(buffer, n, &key).status, DecodeStatus::ok);
  EXPECT_EQ(decode(buffer, n, &other).status, DecodeStatus::bad_tag);
  for (std::size_t k = 12; k < n; ++k) {  // the header's own fields are checked before the tag
    buffer[k] ^= 0x10;
    EXPECT_EQ(decode(buffer, n, &key).status, DecodeStatus::bad_tag) << "byte " << k;
    buffer[k] ^= 0x10;
  }
  buffer[6] = 4;  // another type changes the expected size: not a datagram of the protocol
  EXPECT_EQ(decode(buffer, n, &key).status, DecodeStatus::malformed);
}

TEST(Protocol, ATagIsExpectedExactlyWithAKey) {
  const AuthKey key = test_key();
  unsigned char buffer[kMaxMessageBytes];
  const std::size_t tagged = encode(voltage_message(), buffer, &key);
  EXPECT_EQ(decode(buffer, tagged).status, DecodeStatus::malformed);
  const std::size_t plain = encode(voltage_message(), buffer);
  EXPECT_EQ(decode(buffer, plain, &key).status, DecodeStatus::malformed);
  EXPECT_EQ(decode(buffer, plain).status, DecodeStatus::ok);
}

TEST(Protocol, AnotherVersionsHandshakeDecodesItsHeaderOnly) {
  Message h;
  h.type = MessageType::hello_reply;
  h.version = 1;
  h.sequence = 3;
  unsigned char buffer[kMaxMessageBytes];
  const std::size_t n = encode(h, buffer);
  const Decoded d = decode(buffer, 12);  // a version-1 board's header alone
  EXPECT_EQ(d.status, DecodeStatus::other_version);
  EXPECT_EQ(d.message.version, 1);
  EXPECT_EQ(d.message.sequence, 3u);
  Message v = voltage_message();
  v.version = 1;
  EXPECT_EQ(decode(buffer, encode(v, buffer)).status, DecodeStatus::malformed);  // only the handshake
  (void)n;
}

}  // namespace
