#include "dcservo/os/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <mutex>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/safe_text.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

std::mutex g_inputs_mutex;
std::vector<fs::path> g_inputs;

void note_input(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  const std::lock_guard lock(g_inputs_mutex);
  g_inputs.push_back(std::move(p));
}

[[noreturn]] void refuse(const fs::path& path, const std::string& problem) {
  throw ConfigError(display_path(path), 0, 0, "", problem);
}

std::string too_large(const std::string& size, const InputKind& kind) {
  return "is " + size + " bytes (allowed: at most " + std::to_string(kind.max_bytes) + ")";
}

}  // namespace

int open_input_file(const fs::path& path, const InputKind& kind) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) refuse(path, std::string("cannot open ") + kind.what + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    refuse(path, std::string("cannot read ") + kind.what + ": " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    if (S_ISDIR(st.st_mode)) refuse(path, std::string("is a folder; ") + (*kind.hint ? kind.hint : "give a file") + " inside it");
    refuse(path, std::string("is not a regular file (a device, pipe or socket)") + (*kind.hint ? "; " : "") + kind.hint);
  }
  if (std::uintmax_t(st.st_size) > kind.max_bytes) {
    ::close(fd);
    refuse(path, too_large(std::to_string(st.st_size), kind));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  note_input(path);
  return fd;
}

void check_input_file(const fs::path& path, const InputKind& kind) { ::close(open_input_file(path, kind)); }

std::string read_input_file(const fs::path& path, const InputKind& kind) {
  const int fd = open_input_file(path, kind);
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) {
      try {
        throw_if_interrupted();
      } catch (...) {
        ::close(fd);
        throw;
      }
      continue;
    }
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      refuse(path, std::string("cannot read ") + kind.what + ": " + std::strerror(err));
    }
    if (n == 0) break;
    if (text.size() + std::size_t(n) > kind.max_bytes) {
      ::close(fd);
      refuse(path, too_large("more than " + std::to_string(kind.max_bytes), kind) + "; it grew while read");
    }
    text.append(buf, std::size_t(n));
  }
  ::close(fd);
  return text;
}

std::vector<fs::path> inputs_read() {
  const std::lock_guard lock(g_inputs_mutex);
  return g_inputs;
}

void clear_inputs_read() {
  const std::lock_guard lock(g_inputs_mutex);
  g_inputs.clear();
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto first = cell.find_first_not_of(" \t\r\"");
    const auto last = cell.find_last_not_of(" \t\r\"");
    cells.push_back(first == std::string::npos ? std::string() : cell.substr(first, last - first + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace dcservo::io
