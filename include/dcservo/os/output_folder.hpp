// dcservo/os/output_folder.hpp — a result folder written as one whole (docs/scenario.md, "Output folder").
//
// OutputDirectory(target) refuses (ConfigError, exit status 2) before any work when
//   - target is empty, exists but is not a folder, is a mount point, is a
//     symbolic link whose target does not exist (nothing is created through
//     it), or is a non-empty folder without the dcservo manifest (MANIFEST
//     below): dcservo never replaces a folder it did not write, not even with
//     `force`;
//   - target is, or holds, one of the command's inputs (every file read
//     through input_file.hpp, and options.inputs): replacing it would delete it;
//   - target holds files its manifest does not list (they are named), unless
//     options.force;
//   - another process holds the target's lock (`.<name>.lock` beside it),
//     unless `wait` is set (then it blocks until the lock is free);
//   - the parent is not writable (the staging folder cannot be created).
// It then removes stale staging folders of dead processes (each staging
// folder is flock-ed by its owner; a lock that can be taken is stale) and
// creates a uniquely named staging folder `.<name>.partial-XXXXXX` in the
// target's parent (the symlink-resolved target: same file system).
// commit() writes the manifest, fsyncs every file and folder, and puts the
// staging folder in place in one step: an atomic exchange with the old folder
// (renameat2 RENAME_EXCHANGE), after which the old result is removed. At
// every instant `target` holds one complete result (or, before the first
// commit, nothing). Where the file system lacks the exchange, two renames:
// the old result to `.<name>.previous` (a name no cleanup removes), the new
// one in; if the process dies between them, the next construction (holding
// the lock) moves `.<name>.previous` back, so a complete result is always
// recoverable and never deleted as staging. (Tests force this path with
// DCSERVO_TEST_NO_RENAME_EXCHANGE=1 and stop between the renames with
// DCSERVO_TEST_KILL_BETWEEN_RENAMES=1.) Without commit() the destructor
// removes the staging folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace dcservo::io {

/// The file that marks a folder as a dcservo result (JSON: written_by, version, files).
inline constexpr const char* kManifestName = ".dcservo-manifest.json";

struct OutputOptions {
  bool wait = false;   // block on a held lock instead of refusing
  bool force = false;  // replace a result folder even if it holds files its manifest does not list
  /// Inputs of the command besides the files read through input_file.hpp (e.g. shard folders).
  std::vector<std::filesystem::path> inputs = {};
};

class OutputDirectory {
 public:
  explicit OutputDirectory(std::filesystem::path target, OutputOptions options = {});
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Path inside the staging folder for a relative name (parents created).
  [[nodiscard]] std::filesystem::path stage(const std::filesystem::path& relative);
  /// Writes a file into the staging folder; throws if any write or the close fails.
  void write_text(const std::filesystem::path& relative, const std::string& text);
  [[nodiscard]] const std::filesystem::path& staging() const noexcept { return staging_; }
  [[nodiscard]] const std::filesystem::path& target() const noexcept { return target_; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  int target_lock_fd_ = -1, staging_fd_ = -1;
  bool committed_ = false;
};

}  // namespace dcservo::io
