#include "dcservo/io/output_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "dcservo/io/config_error.hpp"
#include "dcservo/io/interrupt.hpp"
#include "dcservo/io/safe_text.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const fs::path& where, const std::string& problem) {
  throw ConfigError(display_path(where), 0, 0, "", problem);
}
[[noreturn]] void fail(const fs::path& where, const std::string& what, int err) {
  throw std::runtime_error(display_path(where) + ": " + what + ": " + std::strerror(err));
}

/// The target with symlinks resolved, so that the staging folder is on the target's file system.
fs::path resolve(const fs::path& target) {
  fs::path p = fs::absolute(target).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "out/" -> "out"
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) break;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = (link.is_absolute() ? link : p.parent_path() / link).lexically_normal();
  }
  std::error_code ec;
  const fs::path parent = fs::weakly_canonical(p.parent_path(), ec);
  return ec ? p : parent / p.filename();
}

void fsync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | (directory ? O_DIRECTORY : 0));
  if (fd < 0) fail(p, "cannot open for fsync", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !(directory && (err == EINVAL || err == EROFS))) fail(p, "fsync failed", err);
}

/// Takes an exclusive flock on fd; false if it is held elsewhere and !wait.
bool lock(int fd, bool wait) {
  for (;;) {
    if (::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB)) == 0) return true;
    if (errno == EWOULDBLOCK && !wait) return false;
    if (errno == EINTR) {
      throw_if_interrupted();
      continue;
    }
    return false;
  }
}

/// The process umask, read without changing it (umask(2) would race with other threads).
mode_t current_umask() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  unsigned mask = 022;
  if (f) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "Umask: %o", &mask) == 1) break;
    std::fclose(f);
  }
  return mode_t(mask);
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

}  // namespace

OutputDirectory::OutputDirectory(fs::path target, OutputOptions options) {
  if (target.empty()) throw ConfigError("--out", 0, 0, "", "the output folder name is empty");
  target_ = resolve(target);
  const fs::path parent = target_.parent_path();
  const std::string name = target_.filename().string();
  if (name.empty() || name == "." || name == "..")
    refuse(target, "cannot be replaced as a whole (give a folder name, not the root or '..')");

  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) refuse(parent, "cannot create the parent folder: " + ec.message());

  struct stat st {};
  if (::lstat(target_.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) refuse(target, "exists and is not a folder");
    struct stat pst {};
    if (::stat(parent.c_str(), &pst) == 0 && pst.st_dev != st.st_dev)
      refuse(target, "is a mount point; a result folder is replaced as a whole by a rename, which a mount point "
                     "does not allow (give a folder inside it)");
  }

  // Lock the target (the lock file stays beside it: removing it would race).
  const fs::path lock_path = parent / ("." + name + ".lock");
  target_lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (target_lock_fd_ < 0)
    refuse(parent, std::string("is not writable (cannot create the lock file): ") + std::strerror(errno));
  if (!lock(target_lock_fd_, options.wait)) {
    ::close(target_lock_fd_);
    target_lock_fd_ = -1;
    refuse(target, "another dcservo run is writing this folder (lock " + display_path(lock_path) +
                       "); wait for it or pass --wait");
  }

  // Whatever is there must be ours (or nothing).
  if (fs::is_directory(target_, ec) && !fs::is_empty(target_, ec) && !fs::exists(target_ / kManifestName, ec)) {
    ::close(target_lock_fd_);
    target_lock_fd_ = -1;
    refuse(target, std::string("holds files dcservo did not write (no ") + kManifestName +
                       "); it is never replaced: remove it or choose another --out");
  }

  // Stale staging folders of dead processes: their flock is free.
  const std::string prefix = "." + name + ".partial-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    if (!starts_with(e.path().filename().string(), prefix)) continue;
    const int fd = ::open(e.path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      std::error_code rm;
      fs::remove_all(e.path(), rm);
    }
    ::close(fd);
  }

  std::string templ = (parent / (prefix + "XXXXXX")).string();
  if (::mkdtemp(templ.data()) == nullptr) {
    const int err = errno;
    ::close(target_lock_fd_);
    target_lock_fd_ = -1;
    refuse(parent, std::string("is not writable (cannot create the staging folder): ") + std::strerror(err));
  }
  staging_ = templ;
  ::chmod(staging_.c_str(), 0777 & ~current_umask());  // mkdtemp makes it 0700; a result folder is a folder
  staging_fd_ = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (staging_fd_ >= 0) ::flock(staging_fd_, LOCK_EX | LOCK_NB);
}

OutputDirectory::~OutputDirectory() {
  std::error_code ec;
  if (!committed_ && !staging_.empty()) fs::remove_all(staging_, ec);
  if (staging_fd_ >= 0) ::close(staging_fd_);
  if (target_lock_fd_ >= 0) ::close(target_lock_fd_);
}

fs::path OutputDirectory::stage(const fs::path& relative) {
  throw_if_interrupted();
  const fs::path p = staging_ / relative;
  fs::create_directories(p.parent_path());
  return p;
}

void OutputDirectory::write_text(const fs::path& relative, const std::string& text) {
  const fs::path p = stage(relative);
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) fail(p, "cannot write", errno);
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) fail(p, "cannot write", wrote ? errno : err);
}

void OutputDirectory::commit() {
  throw_if_interrupted();
  std::vector<fs::path> files, folders{staging_};
  for (const auto& e : fs::recursive_directory_iterator(staging_)) {
    if (e.is_directory()) folders.push_back(e.path());
    else if (e.is_regular_file()) files.push_back(e.path());
  }
  nlohmann::json manifest;
  manifest["written_by"] = "dcservo";
  manifest["version"] = DCSERVO_VERSION;
  manifest["files"] = nlohmann::json::array();
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(display_path(fs::relative(f, staging_)));
  std::sort(names.begin(), names.end());
  for (const auto& n : names) manifest["files"].push_back(n);
  write_text(kManifestName, manifest.dump(2) + "\n");
  files.push_back(staging_ / kManifestName);
  for (const auto& f : files) fsync_path(f, false);
  for (auto it = folders.rbegin(); it != folders.rend(); ++it) fsync_path(*it, true);

  const fs::path parent = target_.parent_path();
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target_, ec))) {
    if (::rename(staging_.c_str(), target_.c_str()) != 0) fail(target_, "cannot move the result into place", errno);
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    // staging_ now holds the old result
  } else {
    // No atomic exchange on this file system: move the old folder aside, then the new one in.
    std::string aside = (parent / ("." + target_.filename().string() + ".partial-XXXXXX")).string();
    if (::mkdtemp(aside.data()) == nullptr) fail(parent, "cannot move the old result aside", errno);
    const fs::path old = fs::path(aside) / "old";
    if (::rename(target_.c_str(), old.c_str()) != 0) fail(target_, "cannot move the old result aside", errno);
    if (::rename(staging_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      ::rename(old.c_str(), target_.c_str());
      fail(target_, "cannot move the result into place", err);
    }
    staging_ = aside;
  }
  committed_ = true;
  fsync_path(parent, true);
  fs::remove_all(staging_, ec);  // the old result (a later run removes it if this one dies first)
}

}  // namespace dcservo::io
