// Tests of the streamed CSV series (csv_series.hpp): blocks never exceed the
// buffer, the streamed file of `dcservo run` equals the in-memory trace's CSV
// byte for byte and reads back to the trace's values, and a run of 2·10⁶
// samples keeps the CLI's peak memory far below what the trace would take.
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dcservo/run/csv_series.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

#include "test_files.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace dcservo;
using namespace dcservo::io;
using dcservo::test::read;

TEST(CsvSeries, BlocksStayWithinTheBufferAndJoinToTheWholeFile) {
  std::vector<std::size_t> sizes;
  std::string joined;
  CsvSeriesWriter csv([&](const char* data, std::size_t size) {
    sizes.push_back(size);
    joined.append(data, size);
  });
  SignalValues row{};
  const std::size_t rows = 20000;  // rows of the longest numbers: several blocks
  for (std::size_t k = 0; k < rows; ++k) {
    for (std::size_t j = 0; j < row.size(); ++j) row[j] = -1.234567891234e-300 * double(k + j + 1);
    csv.add(row);
  }
  csv.finish();
  ASSERT_GE(sizes.size(), 3u);
  for (const std::size_t s : sizes) EXPECT_LE(s, kCsvBlockBytes);
  std::size_t lines = 0;
  for (const char c : joined) lines += c == '\n';
  EXPECT_EQ(lines, rows + 1);  // header + one line per row, none lost at a block edge
  EXPECT_EQ(joined.back(), '\n');
}

TEST(CsvSeries, StreamedRunEqualsTheInMemoryCsvByteForByte) {
  const fs::path dir = dcservo::test::fresh_test_folder("csv_series_test");
  // 5 s at 1 ms: each CSV spans more than one block; the SMC has finite estimates, the PID NaN ones.
  std::ofstream(dir / "s.toml") << "name = \"stream\"\nduration_s = 5.0\n[sensor]\nmodel = \"encoder\"\n"
                                   "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n"
                                   "[[controller]]\ntype = \"smc-adaptive\"\nname = \"smc a\"\n";
  const auto r = dcservo::test::run_cli("run \"" + (dir / "s.toml").string() + "\" --quiet --out \"" + (dir / "out").string() + "\"", dir);
  ASSERT_EQ(r.status, 0) << r.err;

  const ScenarioResult memory = run_scenario(load_scenario_file((dir / "s.toml").string()));
  for (const auto& c : memory.controllers) {
    const std::string streamed = read(dir / "out" / (file_slug(c.spec.name) + ".csv"));
    ASSERT_GT(streamed.size(), kCsvBlockBytes) << c.spec.name;
    std::ostringstream in_memory;
    write_csv(in_memory, c.trace);
    EXPECT_TRUE(streamed == in_memory.str()) << c.spec.name << ": the streamed CSV differs from the in-memory one";

    // It reads back to the trace: 10 significant digits, NaN as "nan".
    std::istringstream lines(streamed);
    std::string line;
    std::getline(lines, line);
    std::size_t k = 0, mismatches = 0;
    for (; std::getline(lines, line); ++k) {
      std::istringstream cells(line);
      std::string cell;
      for (std::size_t j = 0; std::getline(cells, cell, ','); ++j) {
        if (j == kTerminalVoltageColumn) ++j;  // no driver and no gear: the CSV has no voltage_terminal_v
        const double want = c.trace.columns.at(j).at(k), got = std::strtod(cell.c_str(), nullptr);
        const bool same = std::isnan(want) ? cell == "nan" : std::abs(got - want) <= 1e-9 * std::abs(want);
        mismatches += !same;
      }
    }
    EXPECT_EQ(k, c.trace.size());
    EXPECT_EQ(mismatches, 0u) << c.spec.name;
  }
}

TEST(CsvSeries, PeakMemoryOfALongRunDoesNotGrowWithItsDuration) {
  const fs::path dir = dcservo::test::fresh_test_folder("csv_series_test");
  constexpr double kSamples = 2e6;  // 2000 s at 1 ms
  std::ofstream(dir / "long.toml") << "name = \"long\"\nduration_s = 2000.0\n[reference]\ntype = \"sine\"\n"
                                      "[[controller]]\ntype = \"pid\"\n";
  const std::string out = (dir / "out").string(), scenario = (dir / "long.toml").string();
  std::vector<std::string> args{DCSERVO_CLI, "run", scenario, "--series", "csv", "--quiet", "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, DCSERVO_CLI, nullptr, nullptr, argv.data(), environ), 0);
  int status = 0;
  rusage usage{};
  ASSERT_EQ(::wait4(pid, &status, 0, &usage), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;

  // The trace alone would hold 25 doubles per sample: 400 MB. Streamed, the
  // process holds one 1 MiB block besides its code and libraries.
  const double trace_bytes = kSamples * double(kSignalNames.size()) * sizeof(double);
  const double peak_bytes = double(usage.ru_maxrss) * 1024.0;  // ru_maxrss is in KiB on Linux
  EXPECT_LT(peak_bytes, 64e6) << "peak RSS " << peak_bytes / 1e6 << " MB; the in-memory trace is " << trace_bytes / 1e6 << " MB";

  // Every sample is in the file: its last row is at t = (N − 1)·Ts.
  const fs::path csv = dir / "out" / "pid.csv";
  std::ifstream in(csv, std::ios::binary);
  in.seekg(-4096, std::ios::end);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  tail.pop_back();
  const std::string last = tail.substr(tail.rfind('\n') + 1);
  EXPECT_NEAR(std::strtod(last.c_str(), nullptr), (kSamples - 1) * 1e-3, 1e-6) << last;
  EXPECT_GT(double(fs::file_size(csv)), kSamples * 100.0);
  fs::remove_all(dir);  // half a gigabyte
}

}  // namespace
