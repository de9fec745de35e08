// dcservo/run/csv_series.hpp — a controller's time series as CSV (docs/model.md §10),
// written row by row while the run goes, so that memory does not grow with the duration.
//
// Format: a header line of kSignalNames joined by ',', then one line per
// sample: each value by std::to_chars (general, 10 significant digits), NaN
// as "nan". Rows are formatted into one buffer of kCsvBlockBytes that is
// written out whenever it is nearly full; memory is bounded by that buffer
// whatever the number of samples. The same writer serves in-memory traces
// (results_writer.hpp write_csv), so both paths give the same bytes.
#pragma once

#include <cstdio>
#include <filesystem>
#include <iosfwd>
#include <string>

#include "dcservo/os/output_folder.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

inline constexpr std::size_t kCsvBlockBytes = std::size_t(1) << 20;  // 1 MiB

/// Formats rows into one bounded buffer and hands full blocks to `write`.
class CsvSeriesWriter {
 public:
  /// Where a block goes: a callable taking (const char* data, std::size_t size); throws on failure.
  using BlockWriter = std::function<void(const char*, std::size_t)>;
  /// Formats the header at once; voltage_terminal_v is a column only when `terminal_voltage`.
  explicit CsvSeriesWriter(BlockWriter write, bool terminal_voltage = false);
  void add(const SignalValues& values);
  /// Writes what is left in the buffer (call once, at the end).
  void finish();

 private:
  void flush();
  BlockWriter write_;
  bool terminal_voltage_ = false;
  std::string buffer_;
};

/// CsvSeriesWriter into a new file; close() writes the rest and checks the
/// last write and the close (throws std::runtime_error naming the file).
class CsvSeriesFile {
 public:
  explicit CsvSeriesFile(const std::filesystem::path& path, bool terminal_voltage = false);
  ~CsvSeriesFile();
  CsvSeriesFile(const CsvSeriesFile&) = delete;
  CsvSeriesFile& operator=(const CsvSeriesFile&) = delete;
  void add(const SignalValues& values) { writer_.add(values); }
  void close();

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  CsvSeriesWriter writer_;
};

/// Runs controller `index` of `sc` in double and streams its series to
/// `out`/`prefix`/<file_slug(name)>.csv in the staging folder as it goes; the result's trace stays empty.
/// `table`: as for run_controller.
[[nodiscard]] ControllerResult run_controller_to_csv(OutputDirectory& out, const Scenario& sc, std::size_t index,
                                                     const std::filesystem::path& prefix = {}, const RunPoll& poll = {},
                                                     ReferenceTable<double> table = {});

}  // namespace dcservo::io
