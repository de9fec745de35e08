// dcservo/os/input_file.hpp — the one reader of every input file of every
// command (scenarios and their bases, sweep files, logs, shard summaries and
// rows): bounded, regular files only (docs/scenario.md, "Limits").
//
// open_input_file(path, kind) opens with O_NONBLOCK (a FIFO's open never
// blocks), then fstat: anything but a regular file (a folder, /dev/zero, a
// FIFO, a socket) is refused at once, unread; so is a file larger than
// kind.max_bytes. read_input_file reads the whole file, refusing one that
// grows past the bound while it is read. Refusals are ConfigError (exit
// status 2) naming the file and the allowed size.
//
// Every file opened this way is noted (its canonical path): an output folder
// refuses to replace a folder holding one of the command's inputs
// (output_folder.hpp, inputs_read()).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dcservo::io {

/// What an input is, for messages, and its size bound.
struct InputKind {
  const char* what = "input file";  // "the scenario file", "the log", ...
  const char* hint = "";            // appended to "is not a regular file": e.g. "give a TOML file"
  std::uintmax_t max_bytes = 16u << 20;
};

inline constexpr InputKind kScenarioInput{"the scenario file", "give a TOML file", 16u << 20};
inline constexpr InputKind kSweepInput{"the sweep file", "give a TOML file", 16u << 20};
inline constexpr InputKind kLogInput{"the log", "give a CSV file", 256u << 20};
/// The constants written beside a log (log.json) by excite and rt.
inline constexpr InputKind kLogConstantsInput{"the log's constants (log.json)", "give the log.json written beside the log", 1u << 20};
inline constexpr InputKind kReferenceTableInput{"the reference table", "give a CSV file", 256u << 20};
inline constexpr InputKind kSummaryInput{"the summary", "give a shard's summary.json", 16u << 20};
/// A shard's runs.csv: streamed, not held in memory, so bounded only by the file system.
inline constexpr InputKind kRowsInput{"the rows", "give a shard's runs.csv", UINTMAX_MAX};

/// Opens `path` for reading after the checks above; returns the descriptor (blocking mode restored).
[[nodiscard]] int open_input_file(const std::filesystem::path& path, const InputKind& kind);
/// The checks of open_input_file, the file closed again (for a reader that streams it).
void check_input_file(const std::filesystem::path& path, const InputKind& kind);
/// The whole content of `path`, after the checks above.
[[nodiscard]] std::string read_input_file(const std::filesystem::path& path, const InputKind& kind);

/// The canonical paths of the files opened through this reader since the last clear_inputs_read().
[[nodiscard]] std::vector<std::filesystem::path> inputs_read();
void clear_inputs_read();

/// The cells of one CSV line, each trimmed of blanks and quotes (a trailing comma gives an
/// empty last cell): the logs' and reference tables' rows.
[[nodiscard]] std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace dcservo::io
