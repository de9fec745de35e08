#include "dcservo/os/output_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/safe_text.hpp"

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

/// Where the fallback of commit() keeps the old result between its two renames.
constexpr const char* kPreviousSuffix = ".previous";

/// For tests only (docs/scenario.md, "Output folder"): DCSERVO_TEST_NO_RENAME_EXCHANGE=1 takes the
/// two-rename fallback as on a file system without RENAME_EXCHANGE; DCSERVO_TEST_KILL_BETWEEN_RENAMES=1
/// then kills the process (SIGKILL) between the two renames.
bool atomic_exchange_disabled() {
  const char* e = std::getenv("DCSERVO_TEST_NO_RENAME_EXCHANGE");
  return e && std::string_view(e) == "1";
}
void test_stop_between_renames() {
  const char* e = std::getenv("DCSERVO_TEST_KILL_BETWEEN_RENAMES");
  if (e && std::string_view(e) == "1") ::kill(::getpid(), SIGKILL);
}

/// `--out` as a symlink whose target does not exist is refused: nothing is created through it.
void refuse_dangling_link(const fs::path& target) {
  fs::path p = target;
  if (p.filename().empty()) p = p.parent_path();
  struct stat lst {}, st {};
  if (::lstat(p.c_str(), &lst) != 0 || !S_ISLNK(lst.st_mode)) return;
  if (::stat(p.c_str(), &st) == 0) return;
  const int err = errno;
  std::error_code ec;
  const fs::path to = fs::read_symlink(p, ec);
  refuse(target, "is a symbolic link to " + (ec ? std::string("a path") : "'" + display_path(to) + "'") + ", which " +
                     (err == ENOENT ? "does not exist" : std::string("cannot be followed (") + std::strerror(err) + ")") +
                     "; dcservo does not create a link's target (remove the link or give another --out)");
}

/// p lies in folder (or is it); both absolute and normal.
bool within(const fs::path& p, const fs::path& folder) {
  auto a = p.begin(), b = folder.begin();
  for (; b != folder.end(); ++a, ++b) {
    if (b->empty()) continue;  // a trailing separator
    if (a == p.end() || *a != *b) return false;
  }
  return true;
}

/// An input of the command (a file opened through input_file.hpp, or one of `extra`) inside the folder
/// that would be replaced: replacing it would delete the input.
void refuse_inputs_inside(const fs::path& shown, const fs::path& target, const std::vector<fs::path>& extra) {
  std::error_code ec;
  fs::path folder = fs::weakly_canonical(target, ec);
  if (ec) folder = target;
  std::vector<fs::path> inputs = inputs_read();
  for (const auto& e : extra) {
    std::error_code ec2;
    const fs::path c = fs::weakly_canonical(fs::absolute(e), ec2);
    inputs.push_back(ec2 ? fs::absolute(e).lexically_normal() : c);
  }
  for (const auto& in : inputs)
    if (within(in, folder))
      refuse(shown, (in == folder ? "is " : "holds ") + std::string("'") + display_path(in) +
                        "', an input of this command; replacing the folder would delete it (give another --out, "
                        "or move the input out of it first)");
}

/// The files in a result folder its manifest does not list ("" when there are none).
std::string unlisted_files_problem(const fs::path& folder) {
  std::set<std::string> listed;
  try {
    std::ifstream in(folder / kManifestName, std::ios::binary);
    const nlohmann::json m = nlohmann::json::parse(in);
    for (const auto& f : m.at("files")) listed.insert(f.get<std::string>());
  } catch (const std::exception&) {
    return std::string("has a manifest (") + kManifestName +
           ") that cannot be read, so dcservo cannot tell its files from yours; pass --force to replace it anyway";
  }
  std::vector<std::string> extra;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_directory(ec) && !it->is_symlink(ec)) continue;
    const std::string rel = display_path(fs::relative(it->path(), folder));
    if (rel != kManifestName && !listed.count(rel)) extra.push_back(rel);
  }
  if (extra.empty()) return "";
  std::sort(extra.begin(), extra.end());
  std::string names;
  for (std::size_t n = 0; n < extra.size() && n < 10; ++n) names += (n ? ", " : "") + ("'" + extra[n] + "'");
  if (extra.size() > 10) names += " and " + std::to_string(extra.size() - 10) + " more";
  return "holds " + std::to_string(extra.size()) + " file(s) dcservo did not write (not in its manifest): " + names +
         "; replacing the folder would delete them: move them out, or pass --force to replace it anyway";
}

}  // namespace

OutputDirectory::OutputDirectory(fs::path target, OutputOptions options) {
  if (target.empty()) throw ConfigError("--out", 0, 0, "", "the output folder name is empty");
  refuse_dangling_link(target);
  target_ = resolve(target);
  refuse_inputs_inside(target, target_, options.inputs);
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

  // A kill between the two renames of the fallback (commit()) left the old result aside: put it back.
  const fs::path previous = parent / ("." + name + kPreviousSuffix);
  if (fs::exists(fs::symlink_status(previous, ec))) {
    if (!fs::exists(fs::symlink_status(target_, ec))) {
      if (::rename(previous.c_str(), target_.c_str()) != 0) {
        const int err = errno;
        ::close(target_lock_fd_);
        target_lock_fd_ = -1;
        refuse(target, "is missing and its last result is in " + display_path(previous) +
                           ", which cannot be moved back (" + std::strerror(err) + "); move it back by hand");
      }
    } else {
      fs::remove_all(previous, ec);  // the new result is in place: the old one was left over
    }
  }

  // Whatever is there must be ours (or nothing), and hold only what its manifest lists.
  if (fs::is_directory(target_, ec) && !fs::is_empty(target_, ec)) {
    std::string problem;
    if (!fs::exists(target_ / kManifestName, ec))
      problem = std::string("holds files dcservo did not write (no ") + kManifestName +
                "); it is never replaced, not even with --force: remove it or choose another --out";
    else if (!options.force)
      problem = unlisted_files_problem(target_);
    if (!problem.empty()) {
      ::close(target_lock_fd_);
      target_lock_fd_ = -1;
      refuse(target, problem);
    }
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
  } else if (!atomic_exchange_disabled() &&
             ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    // staging_ now holds the old result
  } else {
    // No atomic exchange on this file system: move the old folder aside under a name no cleanup
    // removes (.<name>.previous), then the new one in. Between the two renames the old result is
    // there, whole; the next run (holding the lock) moves it back if the second rename never came.
    const fs::path previous = parent / ("." + target_.filename().string() + kPreviousSuffix);
    fs::remove_all(previous, ec);  // left over from an earlier fallback whose new result is in place
    if (::rename(target_.c_str(), previous.c_str()) != 0) fail(target_, "cannot move the old result aside", errno);
    fsync_path(parent, true);
    test_stop_between_renames();
    if (::rename(staging_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      ::rename(previous.c_str(), target_.c_str());
      fail(target_, "cannot move the result into place", err);
    }
    staging_ = previous;
  }
  committed_ = true;
  fsync_path(parent, true);
  fs::remove_all(staging_, ec);  // the old result (a later run removes it if this one dies first)
}

}  // namespace dcservo::io
