// Tests of the log.csv column list of src/rt/log_columns.hpp: every column
// reads its own member of LogValues and no other column reads it (set member
// i to a unique value: cell i of a formatted row reads exactly that value, no
// other cell does), the list names every member once, rows and header are
// byte for byte the format the log had as one printf line, a row too long
// for the buffer is refused, the columns shared with the run CSV take its
// names, and docs/hardware.md's table is the list.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dcservo/parameter_fields.hpp"
#include "rt/log_columns.hpp"

namespace dcservo::rt {
namespace {

template <typename Fn>
void each_column(Fn&& fn) {
  std::size_t n = 0;
  for_each_log_column([&](const auto& c) { fn(c, n++); });
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

std::string row(const LogValues& v) {
  char line[1024];
  const int n = format_log_row(v, line, sizeof line);
  EXPECT_GT(n, 0);
  return n > 0 ? std::string(line, std::size_t(n)) : std::string();
}

TEST(LogColumns, EveryColumnReadsExactlyItsMember) {
  each_column([](const auto& c, std::size_t i) {
    using M = std::decay_t<decltype(LogValues{}.*c.member)>;
    LogValues v{};
    const M want = M(100 + 3 * i);
    v.*c.member = want;
    std::string text = row(v);
    ASSERT_EQ(text.back(), '\n');
    text.pop_back();
    const std::vector<std::string> cells = split(text);
    ASSERT_EQ(cells.size(), kLogColumnCount);
    for (std::size_t k = 0; k < kLogColumnCount; ++k) {
      const double got = std::strtod(cells[k].c_str(), nullptr);
      if (k == i) {
        EXPECT_EQ(got, double(want)) << c.name;
      } else {
        EXPECT_NE(got, double(want)) << "column " << k << " reads the member of " << c.name;
      }
    }
  });
}

TEST(LogColumns, ListNamesEveryMemberOnce) {
  int same = 0;
  std::set<std::string_view> names;
  each_column([&](const auto& a, std::size_t i) {
    names.insert(a.name);
    each_column([&](const auto& b, std::size_t k) {
      if constexpr (std::is_same_v<decltype(a.member), decltype(b.member)>) {
        if (k != i && a.member == b.member) {
          ++same;
          ADD_FAILURE() << a.name << " and " << b.name << " read the same member";
        }
      }
    });
  });
  EXPECT_EQ(same, 0);
  EXPECT_EQ(names.size(), kLogColumnCount);
  EXPECT_EQ(kLogColumnCount, detail::aggregate_member_count<LogValues>());
}

// The log as it was written by one snprintf before the list: the same bytes.
TEST(LogColumns, RowsAndHeaderAreTheFormatOfTheLog) {
  EXPECT_EQ(log_header(),
            "t_s,voltage_v,encoder_counts,angle_rad,omega_meas_rad_per_s,theta_ref_rad,omega_ref_rad_per_s,"
            "error_rad,voltage_cmd_v,sigma,rho,a_hat_per_s,b_hat,hw_time_s,wake_latency_us,period_us,work_us,"
            "link_status,hw_faults,faults\n");
  LogValues v{0.123456789012, -11.987654321, -9223372036854775807LL, 1.0 / 3.0, -2e-7, 3.14159265358979,
              1e300, NAN, 5.5, -INFINITY, 20.0, 1.25e-5, 12345678.9, 64950.9808123, -3999.8104999, 2000.0004999,
              39.1144, 2, 4294967295u, 65u};
  char want[1024];
  std::snprintf(want, sizeof want,
                "%.10g,%.9g,%" PRId64 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.3f,%.3f,%.3f,%d,%u,%u\n",
                v.t_s, v.voltage_v, v.encoder_counts, v.angle_rad, v.omega_meas_rad_per_s, v.theta_ref_rad,
                v.omega_ref_rad_per_s, v.error_rad, v.voltage_cmd_v, v.sigma, v.rho,
                v.a_hat_per_s, v.b_hat, v.hw_time_s, v.wake_latency_us, v.period_us, v.work_us,
                v.link_status, v.hw_faults, v.faults);
  EXPECT_EQ(row(v), want);
}

TEST(LogColumns, ARowLongerThanTheBufferIsRefused) {
  char line[32];
  EXPECT_EQ(format_log_row(LogValues{}, line, sizeof line), -1);
  char fits[64];
  EXPECT_EQ(format_log_row(LogValues{}, fits, sizeof fits), 52);  // 17 "0", 3 "0.000", 19 commas, newline
}

TEST(LogColumns, ColumnsOfARunSignalTakeItsName) {
  std::set<std::string_view> shared;
  for_each_log_column([&](const auto& c) {
    for (std::string_view s : kSignalNames)
      if (s == c.name) shared.insert(c.name);
  });
  const std::set<std::string_view> want = {"t_s", "voltage_v", "omega_meas_rad_per_s", "theta_ref_rad",
                                           "omega_ref_rad_per_s", "voltage_cmd_v", "sigma", "rho",
                                           "a_hat_per_s", "b_hat", "faults"};
  EXPECT_EQ(shared, want);
}

// docs/hardware.md's log.csv table has one row per column: name and meaning from the list.
TEST(LogColumns, HardwareDocTableIsTheList) {
  const std::string path = std::string(DCSERVO_SOURCE_DIR) + "/docs/hardware.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::ostringstream text;
  text << in.rdbuf();
  for_each_log_column([&](const auto& c) {
    const std::string line = "| `" + std::string(c.name) + "` | " + std::string(c.meaning) + " |\n";
    EXPECT_NE(text.str().find(line), std::string::npos) << "docs/hardware.md has no row\n" << line;
  });
}

}  // namespace
}  // namespace dcservo::rt
