// src/rt/auth_key.hpp — the shared key that authenticates the UDP link
// (docs/hardware.md "Keys and authentication"), the MAC of a datagram and the
// host's random session id.
//
// MAC: tag = HMAC-SHA-512-256(key, datagram) = the first 32 bytes of
// HMAC-SHA-512 with the 32-byte key over every byte before the tag
// (libsodium crypto_auth; verified with crypto_auth_verify, constant time).
// Key file: one line of 64 hexadecimal digits (the 32 key bytes in order,
// either case), an optional trailing newline, nothing else; a regular file
// that neither group nor others may read, write or execute (mode 0600 or
// 0400), as ssh demands of a private key. `dcservo keygen FILE` writes one.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace dcservo::rt {

inline constexpr std::size_t kAuthKeyBytes = 32;  // crypto_auth_KEYBYTES
inline constexpr std::size_t kAuthTagBytes = 32;  // crypto_auth_BYTES

struct AuthKey {
  std::array<unsigned char, kAuthKeyBytes> bytes{};
};

/// tag ← HMAC-SHA-512-256(key, data[0, size)). noexcept, no allocation.
void auth_tag(const unsigned char* data, std::size_t size, const AuthKey& key, unsigned char* tag) noexcept;
/// Whether tag is the MAC of data[0, size) (constant time).
[[nodiscard]] bool auth_verify(const unsigned char* data, std::size_t size, const AuthKey& key,
                               const unsigned char* tag) noexcept;

/// A random 64-bit session id from libsodium's randombytes_buf, never 0.
/// Throws std::runtime_error when libsodium cannot initialise.
[[nodiscard]] std::uint64_t random_session_id();

/// The key in a key file; ConfigError (exit 2, `what` names the option) when
/// the file cannot be read, is not a regular file, is readable or writable by
/// group or others, or does not hold exactly 64 hex digits.
[[nodiscard]] AuthKey read_key_file(const std::string& path, const std::string& what);
/// The 64 hex digits of a key file's line (lower case).
[[nodiscard]] std::string key_hex(const AuthKey& key);
/// Parses 64 hex digits; false when text is not exactly that.
[[nodiscard]] bool parse_key_hex(const std::string& text, AuthKey& key) noexcept;

/// Writes a new random key to path (mode 0600, created, never overwritten):
/// ConfigError when path exists; std::runtime_error when a write fails (the
/// partial file is removed).
void write_new_key_file(const std::string& path);

}  // namespace dcservo::rt
