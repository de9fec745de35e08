// dcservo/io/output_folder.hpp — a result folder written as one whole (docs/scenario.md, "Output folder").
//
// OutputDirectory(target) refuses (ConfigError, exit status 2) before any work when
//   - target is empty, exists but is not a folder, is a mount point, or is a
//     non-empty folder without the dcservo manifest (MANIFEST below): dcservo
//     never replaces a folder it did not write;
//   - another process holds the target's lock (`.<name>.lock` beside it),
//     unless `wait` is set (then it blocks until the lock is free);
//   - the parent is not writable (the staging folder cannot be created).
// It then removes stale staging folders of dead processes (each staging
// folder is flock-ed by its owner; a lock that can be taken is stale) and
// creates a uniquely named staging folder `.<name>.partial-XXXXXX` in the
// target's parent (the symlink-resolved target: same file system).
// commit() writes the manifest, fsyncs every file and folder, and puts the
// staging folder in place in one step: an atomic exchange with the old folder
// (renameat2 RENAME_EXCHANGE; two renames where the file system lacks it),
// after which the old result is removed. At every instant `target` holds one
// complete result (or, before the first commit, nothing). Without commit()
// the destructor removes the staging folder.
#pragma once

#include <filesystem>
#include <string>

namespace dcservo::io {

/// The file that marks a folder as a dcservo result (JSON: written_by, version, files).
inline constexpr const char* kManifestName = ".dcservo-manifest.json";

struct OutputOptions {
  bool wait = false;  // block on a held lock instead of refusing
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
