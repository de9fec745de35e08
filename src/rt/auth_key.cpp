#include "rt/auth_key.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "rt/refusal.hpp"

namespace dcservo::rt {
namespace {

static_assert(kAuthKeyBytes == crypto_auth_KEYBYTES && kAuthTagBytes == crypto_auth_BYTES);

void init_sodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not initialise");
}

int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

void auth_tag(const unsigned char* data, std::size_t size, const AuthKey& key, unsigned char* tag) noexcept {
  crypto_auth(tag, data, size, key.bytes.data());
}

bool auth_verify(const unsigned char* data, std::size_t size, const AuthKey& key, const unsigned char* tag) noexcept {
  return crypto_auth_verify(tag, data, size, key.bytes.data()) == 0;
}

std::uint64_t random_session_id() {
  init_sodium();
  std::uint64_t id = 0;
  while (id == 0) randombytes_buf(&id, sizeof id);
  return id;
}

std::string key_hex(const AuthKey& key) {
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (unsigned char b : key.bytes) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

bool parse_key_hex(const std::string& text, AuthKey& key) noexcept {
  if (text.size() != 2 * kAuthKeyBytes) return false;
  for (std::size_t n = 0; n < kAuthKeyBytes; ++n) {
    const int hi = hex_digit(text[2 * n]), lo = hex_digit(text[2 * n + 1]);
    if (hi < 0 || lo < 0) return false;
    key.bytes[n] = static_cast<unsigned char>(hi * 16 + lo);
  }
  return true;
}

AuthKey read_key_file(const std::string& path, const std::string& what) {
  const std::string where = what + " '" + path + "'";
  // O_NONBLOCK: a FIFO must not block the open; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) throw refusal(where + ": " + std::strerror(errno));
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw refusal(where + ": not a regular file (a key file is 64 hex digits on one line, docs/hardware.md)");
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
    throw refusal(where + ": permissions " + mode +
                  " are too open: the key must not be accessible by group or others (chmod 600 the file)");
  }
  char buffer[2 * kAuthKeyBytes + 3];
  std::size_t n = 0;
  for (;;) {
    const ssize_t r = ::read(fd, buffer + n, sizeof buffer - n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    n += std::size_t(r);
    if (n == sizeof buffer) break;
  }
  ::close(fd);
  std::string text(buffer, n);
  sodium_memzero(buffer, sizeof buffer);
  if (!text.empty() && text.back() == '\n') text.pop_back();
  AuthKey key;
  const bool ok = parse_key_hex(text, key);
  sodium_memzero(text.data(), text.size());
  if (!ok) throw refusal(where + ": not a key (expected exactly 64 hex digits on one line, e.g. from `dcservo keygen`)");
  return key;
}

void write_new_key_file(const std::string& path) {
  init_sodium();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int e = errno;
    if (e == EEXIST) throw refusal("keygen '" + path + "': exists (a key is never overwritten; remove it first)");
    throw refusal("keygen '" + path + "': " + std::strerror(e));
  }
  AuthKey key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  std::string line = key_hex(key) + "\n";
  sodium_memzero(key.bytes.data(), key.bytes.size());
  bool ok = ::fchmod(fd, 0600) == 0;
  std::size_t done = 0;
  while (ok && done < line.size()) {
    const ssize_t w = ::write(fd, line.data() + done, line.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) ok = false;
    else done += std::size_t(w);
  }
  sodium_memzero(line.data(), line.size());
  const int e = errno;
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    ::unlink(path.c_str());
    throw std::runtime_error("keygen '" + path + "': " + std::strerror(errno != 0 ? errno : e));
  }
}

}  // namespace dcservo::rt
