// Tests of the signal list of include/dcservo/sample_record.hpp: every column
// reads its own member of SampleRecord and no other column reads it (set
// member i to a unique value: column i of signal_values and of a CSV row reads
// exactly that value, no other column does), the list names every member
// once, the one computed column, the controller's signals reach their columns,
// and docs/scenario.md's column table is the list's names, meanings and units.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dcservo/run/csv_series.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {
namespace {

using Record = SampleRecord<double>;

/// Calls fn(column, index) for every column.
/// `text` as a Markdown table cell ('|' escaped).
std::string markdown_cell(std::string_view text) {
  std::string out;
  for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

template <typename Fn>
void each_column(Fn&& fn) {
  std::size_t n = 0;
  std::apply([&](const auto&... c) { (fn(c, n++), ...); }, kSignalColumns<double>);
}

template <typename C>
constexpr bool is_member_column = requires(C c) { c.member; };

/// A value of column i's member type that no other column of a zero record holds.
template <typename M>
M unique_value(std::size_t i) {
  return M(1000 + 7 * i);
}

/// The header and one row of CsvSeriesWriter (with voltage_terminal_v), by column name.
std::map<std::string, double> csv_row(const Record& r) {
  std::string text;
  io::CsvSeriesWriter csv([&](const char* d, std::size_t n) { text.append(d, n); }, true);
  csv.add(signal_values(r));
  csv.finish();
  std::istringstream lines(text);
  std::string header, row, name, cell;
  std::getline(lines, header);
  std::getline(lines, row);
  std::istringstream names(header), cells(row);
  std::map<std::string, double> out;
  while (std::getline(names, name, ',') && std::getline(cells, cell, ',')) out[name] = std::strtod(cell.c_str(), nullptr);
  EXPECT_EQ(out.size(), kSignalCount) << header;
  return out;
}

TEST(SampleRecord, EveryColumnReadsExactlyItsMember) {
  each_column([](const auto& c, std::size_t i) {
    if constexpr (is_member_column<std::decay_t<decltype(c)>>) {
      using M = std::remove_reference_t<decltype(Record{}.*c.member)>;
      Record r{};
      r.*c.member = unique_value<M>(i);
      const double want = double(unique_value<M>(i));
      const auto values = signal_values(r);
      const auto row = csv_row(r);
      for (std::size_t j = 0; j < kSignalCount; ++j) {
        const std::string name(kSignalNames[j]);
        if (j == i) {
          EXPECT_EQ(values[j], want) << name;
          EXPECT_EQ(row.at(name), want) << name << " in the CSV";
        } else {
          EXPECT_NE(values[j], want) << name << " reads the member of " << kSignalNames[i];
          EXPECT_NE(row.at(name), want) << name << " reads the member of " << kSignalNames[i] << " in the CSV";
        }
      }
    }
  });
}

TEST(SampleRecord, ListNamesEveryMemberOnceAndEveryNameOnce) {
  std::size_t members = 0;
  std::vector<std::size_t> same;
  each_column([&](const auto& a, std::size_t i) {
    if constexpr (is_member_column<std::decay_t<decltype(a)>>) {
      ++members;
      EXPECT_EQ(signal_index(a.member), i) << kSignalNames[i] << ": its member is listed first by another column";
    }
  });
  EXPECT_EQ(members, detail::aggregate_member_count<Record>());
  for (std::size_t i = 0; i < kSignalCount; ++i)
    for (std::size_t j = i + 1; j < kSignalCount; ++j) EXPECT_NE(kSignalNames[i], kSignalNames[j]);
  EXPECT_EQ(kSignalNames[kTerminalVoltageColumn], "voltage_terminal_v");
  EXPECT_EQ(signal_name(&Record::omega_meas_rad_per_s), "omega_meas_rad_per_s");
}

TEST(SampleRecord, TrueErrorIsComputedFromTheTrueAngle) {
  Record r{};
  r.theta_ref_rad = 1.0;
  r.theta_rad = 0.25;
  r.theta_meas_rad = 0.5;  // not the measured one
  const std::size_t n = std::size_t(std::find(kSignalNames.begin(), kSignalNames.end(), "true_error_deg") - kSignalNames.begin());
  ASSERT_LT(n, kSignalCount);
  EXPECT_DOUBLE_EQ(signal_values(r)[n], 0.75 * 180.0 / 3.141592653589793);
  SampleRecord<float> f{};
  f.theta_ref_rad = 1.0f;
  f.theta_rad = 0.25f;
  EXPECT_DOUBLE_EQ(signal_values(f)[n], 0.75 * 180.0 / 3.141592653589793);
}

TEST(SampleRecord, ControllerSignalsReachTheirColumns) {
  const auto& list = kControllerSignalColumns<double>;
  EXPECT_EQ(list.size(), detail::aggregate_member_count<ControllerSignals<double>>());
  for (std::size_t i = 0; i < list.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(list[i].from, list[j].from) << i << " and " << j << " copy the same controller signal";
      EXPECT_NE(list[i].to, list[j].to) << i << " and " << j << " fill the same column";
    }
    ControllerSignals<double> s{};
    s.*list[i].from = 1000.0 + double(i);
    Record r{};
    copy_controller_signals(r, s);
    const auto values = signal_values(r);
    const std::size_t column = signal_index(list[i].to);
    ASSERT_LT(column, kSignalCount);
    for (std::size_t j = 0; j < kSignalCount; ++j) {
      if (j == column) {
        EXPECT_EQ(values[j], 1000.0 + double(i)) << kSignalNames[j];
      } else if (!std::isnan(values[j])) {
        EXPECT_NE(values[j], 1000.0 + double(i)) << kSignalNames[j];
      }
    }
  }
}

// docs/scenario.md's CSV table has one row per column: name, meaning and unit from the list.
TEST(SampleRecord, ScenarioDocTableIsTheList) {
  const std::string path = std::string(DCSERVO_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::ostringstream text;
  text << in.rdbuf();
  for (std::size_t n = 0; n < kSignalCount; ++n) {
    const std::string row = "| `" + std::string(kSignalNames[n]) + "` | " + markdown_cell(kSignalMeanings[n]) + " | " +
                            std::string(kSignalUnits[n]) + " |\n";
    EXPECT_NE(text.str().find(row), std::string::npos) << "docs/scenario.md has no row\n" << row;
  }
}

}  // namespace
}  // namespace dcservo
