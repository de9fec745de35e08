#include "dcservo/run/csv_series.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "dcservo/run/results_writer.hpp"
#include "dcservo/os/safe_text.hpp"

namespace dcservo::io {

namespace {

// The longest row: every value at most 17 characters ("-1.234567891e-308") plus its separator.
constexpr std::size_t kMaxRowBytes = kSignalNames.size() * 18 + 1;

[[noreturn]] void fail(const std::filesystem::path& p, const char* what, int err) {
  throw std::runtime_error(display_path(p) + ": " + what + ": " + std::strerror(err));
}

}  // namespace

CsvSeriesWriter::CsvSeriesWriter(BlockWriter write, bool terminal_voltage)
    : write_(std::move(write)), terminal_voltage_(terminal_voltage) {
  buffer_.reserve(kCsvBlockBytes);
  for (std::size_t j = 0; j < kSignalNames.size(); ++j) {
    if (j == kTerminalVoltageColumn && !terminal_voltage_) continue;
    if (j) buffer_ += ',';
    buffer_ += kSignalNames[j];
  }
  buffer_ += '\n';
}

void CsvSeriesWriter::add(const SignalValues& values) {
  if (buffer_.size() + kMaxRowBytes > kCsvBlockBytes) flush();
  char row[kMaxRowBytes + 32];
  char* p = row;
  char* const end = row + sizeof row;
  for (std::size_t j = 0; j < values.size(); ++j) {
    if (j == kTerminalVoltageColumn && !terminal_voltage_) continue;
    if (j) *p++ = ',';
    const double v = values[j];
    if (std::isnan(v)) {
      std::memcpy(p, "nan", 3);
      p += 3;
    } else {
      p = std::to_chars(p, end, v, std::chars_format::general, 10).ptr;
    }
  }
  *p++ = '\n';
  buffer_.append(row, p);
}

void CsvSeriesWriter::flush() {
  if (!buffer_.empty()) write_(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void CsvSeriesWriter::finish() { flush(); }

CsvSeriesFile::CsvSeriesFile(const std::filesystem::path& path, bool terminal_voltage)
    : path_(path), writer_([this](const char* data, std::size_t size) {
        if (std::fwrite(data, 1, size, file_) != size) fail(path_, "cannot write", errno);
      }, terminal_voltage) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) fail(path, "cannot write", errno);
  std::setvbuf(file_, nullptr, _IONBF, 0);  // the writer's blocks are the buffer
}

CsvSeriesFile::~CsvSeriesFile() {
  if (file_) std::fclose(file_);
}

void CsvSeriesFile::close() {
  writer_.finish();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail(path_, "cannot write", errno);
}

ControllerResult run_controller_to_csv(OutputDirectory& out, const Scenario& sc, std::size_t index,
                                       const std::filesystem::path& prefix, const RunPoll& poll,
                                       ReferenceTable<double> table) {
  CsvSeriesFile csv(out.stage(prefix / (file_slug(sc.controllers.at(index).name) + ".csv")), sc.has_terminal_voltage());
  ControllerResult result =
      run_controller<double>(sc, index, [&csv](const SignalValues& v) { csv.add(v); }, poll, table);
  csv.close();
  return result;
}

}  // namespace dcservo::io
