// Tests of motor_log.hpp: a log round-trips through CSV (counts → the middle
// of the count); every bad input of docs/model.md §11 is refused with a
// message naming its row or column; every column of kLogColumns is read, and
// docs/model.md §11's table is that list.
#include <gtest/gtest.h>
#include <iomanip>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/lab/motor_log.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "test_files.hpp"

namespace {

using namespace dcservo::io;

std::string good_log(std::size_t rows = 200) {
  std::ostringstream s;
  s << "t_s,voltage_v,encoder_counts,current_a\n";
  for (std::size_t k = 0; k < rows; ++k) s << k * 0.001 << ',' << (k / 10 % 2 == 0 ? 1.5 : -1.5) << ',' << k / 3 << ",0.1\n";
  return s.str();
}

std::string refusal(const std::string& text) {
  std::istringstream in(text);
  try {
    (void)parse_motor_log(in, "log.csv");
  } catch (const LogError& e) {
    return e.what();
  }
  return "";
}

std::string replace_line(std::string text, int line, const std::string& with) {
  std::size_t start = 0;
  for (int n = 1; n < line; ++n) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  return text.replace(start, end - start, with);
}

TEST(MotorLog, CountsBecomeTheMiddleOfTheCountAndRoundTrip) {
  std::istringstream in(good_log());
  const MotorLog log = parse_motor_log(in, "log.csv");
  ASSERT_EQ(log.size(), 200u);
  EXPECT_NEAR(log.sample_time_s > 0 ? log.sample_time_s : 0.001, 0.001, 1e-12);
  EXPECT_NEAR(log.angle_rad[9], (3 + 0.5) * 2 * std::numbers::pi / 2048, 1e-15);
  EXPECT_EQ(log.current_a.size(), 200u);
  std::stringstream out;
  write_motor_log(out, log);
  EXPECT_EQ(out.str().substr(0, out.str().find('\n')), "t_s,voltage_v,encoder_counts,current_a");
  const MotorLog again = parse_motor_log(out, "again");
  for (std::size_t k = 0; k < log.size(); ++k) EXPECT_DOUBLE_EQ(again.angle_rad[k], log.angle_rad[k]);
}

TEST(MotorLog, AnglesInRadiansAreTakenAsTheyAre) {
  std::string text = "t_s,angle_rad,voltage_v,extra\n";
  for (int k = 0; k < 150; ++k) text += std::to_string(k * 0.002) + "," + std::to_string(0.01 * k) + "," + (k % 7 ? "1" : "-1") + ",x\n";
  std::istringstream in(text);
  const MotorLog log = parse_motor_log(in, "log.csv");
  EXPECT_FALSE(log.counts_per_rev.has_value());
  EXPECT_DOUBLE_EQ(log.angle_rad[100], 1.0);
  EXPECT_TRUE(log.current_a.empty());
}

// A `dcservo run` CSV (t_s, voltage_v, theta_meas_rad, ...; no encoder_counts
// or angle_rad) is a log: its measured angle is read and the closed-loop run
// identifies the plant that produced it.
TEST(MotorLog, ARunCsvIsALogThroughItsMeasuredAngle) {
  const auto dir = dcservo::test::fresh_test_folder("motor_log_test");
  std::ofstream(dir / "s.toml") << "name = \"closed loop\"\nduration_s = 2.0\n[plant]\nattachment = \"disk\"\n"
                                   "[sensor]\nmodel = \"encoder\"\n[reference]\ntype = \"sine\"\n"
                                   "[[controller]]\ntype = \"pid\"\nname = \"pid\"\n";
  const auto r = dcservo::test::run_cli("run \"" + (dir / "s.toml").string() + "\" --quiet --out \"" + (dir / "run").string() + "\"", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const MotorLog log = read_motor_log(dir / "run" / "pid.csv");
  ASSERT_EQ(log.size(), 2000u);
  EXPECT_FALSE(log.counts_per_rev.has_value());
  const Identification id = identify(log);
  const FirstOrderTruth truth = first_order_truth(load_scenario_file((dir / "s.toml").string()).motor);
  EXPECT_NEAR(id.a_per_s.value, truth.a_per_s, 0.01 * truth.a_per_s);
  EXPECT_NEAR(id.b_rad_per_s2_per_v.value, truth.b_rad_per_s2_per_v, 0.01 * truth.b_rad_per_s2_per_v);
}

// Each angle source of kLogColumns, alone beside the time and the voltage, is the angle
// (counts as the middle of the count, radians as they are); the current column is read.
TEST(MotorLog, EveryListedColumnIsRead) {
  const MotorLogColumn& time = motor_log_column(LogColumnRole::time);
  const MotorLogColumn& voltage = motor_log_column(LogColumnRole::voltage);
  const MotorLogColumn& current = motor_log_column(LogColumnRole::current);
  int sources = 0;
  for (const MotorLogColumn& c : kLogColumns) {
    if (!is_angle_source(c.role)) continue;
    ++sources;
    const bool counts = c.role == LogColumnRole::counts;
    std::string text = std::string(time.name) + ",extra," + std::string(c.name) + "," + std::string(voltage.name) +
                       "," + std::string(current.name) + "\n";
    for (int k = 0; k < 150; ++k)
      text += std::to_string(k * 0.002) + ",7," + (counts ? std::to_string(k) : std::to_string(0.01 * k)) + "," +
              (k % 7 ? "1" : "-1") + ",0.25\n";
    std::istringstream in(text);
    const MotorLog log = parse_motor_log(in, "log.csv");
    ASSERT_EQ(log.size(), 150u) << c.name;
    EXPECT_EQ(log.counts_per_rev.has_value(), counts) << c.name;
    const double expected = counts ? (100 + 0.5) * 2 * std::numbers::pi / 2048 : 1.0;
    EXPECT_NEAR(log.angle_rad[100], expected, 1e-12) << c.name;
    EXPECT_DOUBLE_EQ(log.voltage_v[7], -1.0) << c.name;
    EXPECT_DOUBLE_EQ(log.time_s[100], 0.2) << c.name;
    ASSERT_EQ(log.current_a.size(), 150u) << c.name;
    EXPECT_DOUBLE_EQ(log.current_a[3], 0.25) << c.name;
  }
  EXPECT_EQ(sources, 3);
  // The order of preference: with every source present, the first listed is the angle.
  std::string all = "t_s,voltage_v,theta_meas_rad,angle_rad,encoder_counts\n";
  for (int k = 0; k < 150; ++k)
    all += std::to_string(k * 0.002) + "," + (k % 7 ? "1" : "-1") + ",5," + std::to_string((k + 0.5) * 2 * std::numbers::pi / 2048) + "," + std::to_string(k) + "\n";
  std::istringstream in(all);
  EXPECT_TRUE(parse_motor_log(in, "log.csv").counts_per_rev.has_value());
}

// docs/model.md §11's column table has one row per column of kLogColumns, in its order.
TEST(MotorLog, TheDocsTableIsTheList) {
  std::ifstream f(std::string(DCSERVO_SOURCE_DIR) + "/docs/model.md");
  std::stringstream text;
  text << f.rdbuf();
  std::size_t at = 0;
  for (const MotorLogColumn& c : kLogColumns) {
    const std::string row = log_column_doc_row(c);
    const std::size_t found = text.str().find("\n" + row + "\n");
    EXPECT_NE(found, std::string::npos) << "docs/model.md has no row\n" << row;
    if (found != std::string::npos) {
      EXPECT_GT(found, at) << "out of the list's order: " << row;
      at = found;
    }
  }
}

// The messages name the columns as the list does.
TEST(MotorLog, MessagesNameTheListedColumns) {
  EXPECT_EQ(log_angle_sources(), "encoder_counts, angle_rad or theta_meas_rad");
  const std::string r = refusal("");
  EXPECT_NE(r.find("expected a header row t_s,voltage_v,encoder_counts|angle_rad|theta_meas_rad[,current_a]"),
            std::string::npos) << r;
  const std::string m = refusal(replace_line(good_log(), 1, "t_s,encoder_counts,current_a"));
  EXPECT_NE(m.find("the header must name t_s, voltage_v and encoder_counts, angle_rad or theta_meas_rad"),
            std::string::npos) << m;
}

TEST(MotorLog, AnUnreadableFileGivesTheReason) {
  try {
    (void)read_motor_log(dcservo::test::fresh_test_folder("motor_log_test") / "absent.csv");
    FAIL() << "no error";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the log: No such file or directory"), std::string::npos) << e.what();
  }
}

TEST(MotorLog, MissingColumnsAreNamed) {
  EXPECT_NE(refusal(replace_line(good_log(), 1, "t_s,encoder_counts,current_a")).find("'voltage_v'"), std::string::npos);
  EXPECT_NE(refusal(replace_line(good_log(), 1, "time,voltage_v,encoder_counts")).find("'t_s'"), std::string::npos);
  EXPECT_NE(refusal(replace_line(good_log(), 1, "t_s,voltage_v,angle")).find("none of encoder_counts, angle_rad, theta_meas_rad"),
            std::string::npos);
}

TEST(MotorLog, NonNumericAndNonFiniteCellsNameRowAndColumn) {
  const std::string a = refusal(replace_line(good_log(), 51, "0.049,abc,16,0.1"));
  EXPECT_NE(a.find("row 51"), std::string::npos) << a;
  EXPECT_NE(a.find("'voltage_v'"), std::string::npos) << a;
  const std::string b = refusal(replace_line(good_log(), 8, "0.006,1.5,nan,0.1"));
  EXPECT_NE(b.find("row 8"), std::string::npos) << b;
  EXPECT_NE(b.find("'encoder_counts'"), std::string::npos) << b;
  const std::string c = refusal(replace_line(good_log(), 9, "0.007,1.5,2,inf"));
  EXPECT_NE(c.find("'current_a'"), std::string::npos) << c;
  EXPECT_NE(refusal(replace_line(good_log(), 9, "0.007,1.5,2.5,0.1")).find("integers"), std::string::npos);
  EXPECT_NE(refusal(replace_line(good_log(), 9, "0.007,1.5,,0.1")).find("empty cell"), std::string::npos);
}

TEST(MotorLog, NonMonotonicTimeNamesTheRowAndUnevenTimeIsAccepted) {
  const std::string a = refusal(replace_line(good_log(), 31, "0.028,1.5,9,0.1"));  // t repeats 0.028
  EXPECT_NE(a.find("row 31"), std::string::npos) << a;
  EXPECT_NE(a.find("not increasing"), std::string::npos) << a;
  // An uneven step is a board's log, integrated over its intervals (the gap rule: identification_test).
  EXPECT_EQ(refusal(replace_line(good_log(), 41, "0.0395,1.5,13,0.1")), "");
}

TEST(MotorLog, TooShortConstantVoltageOrOnlySaturatedIsRefused) {
  EXPECT_NE(refusal(good_log(99)).find("at least 100"), std::string::npos);
  EXPECT_EQ(refusal(good_log(100)), "");
  std::string constant = "t_s,voltage_v,angle_rad\n", saturated = constant;
  for (int k = 0; k < 200; ++k) {
    constant += std::to_string(k * 0.001) + ",2.0," + std::to_string(k * 0.01) + "\n";
    saturated += std::to_string(k * 0.001) + "," + (k % 20 < 10 ? "5.0" : "-5.0") + "," + std::to_string(k * 0.01) + "\n";
  }
  EXPECT_NE(refusal(constant).find("never changes"), std::string::npos);
  EXPECT_NE(refusal(saturated).find("saturated"), std::string::npos);
  EXPECT_NE(refusal("").find("empty"), std::string::npos);
}


TEST(MotorLog, AByteOrderMarkIsAcceptedAsTheTomlLoaderDoes) {
  std::istringstream in("\xEF\xBB\xBF" + good_log());
  EXPECT_EQ(parse_motor_log(in, "log.csv").size(), 200u);
}

TEST(MotorLog, CountsBeyondTwoToThe53AreRefusedWithTheirRow) {
  const std::string r = refusal(replace_line(good_log(), 5, "0.003,1.5,18014398509481984,0.1"));
  EXPECT_NE(r.find("row 5"), std::string::npos) << r;
  EXPECT_NE(r.find("2^53"), std::string::npos) << r;
}

TEST(MotorLog, EncoderCountsAndAngleMustAgree) {
  // Both columns: θ = (n + ½)·Δ agrees; one row whose angle is far from its count is named.
  std::ostringstream s;
  const double count_rad = 2.0 * std::numbers::pi / 2048;
  s << "t_s,voltage_v,encoder_counts,angle_rad\n" << std::setprecision(17);
  for (int k = 0; k < 200; ++k) s << k * 0.001 << ',' << (k / 10 % 2 == 0 ? 1.5 : -1.5) << ',' << k / 3 << ',' << (k / 3 + 0.3) * count_rad << '\n';
  EXPECT_EQ(refusal(s.str()), "");
  const std::string r = refusal(replace_line(s.str(), 8, "0.006,1.5,2,1.0"));
  EXPECT_NE(r.find("row 8, column 'angle_rad'"), std::string::npos) << r;
  EXPECT_NE(r.find("contradicts encoder_counts"), std::string::npos) << r;
}
}  // namespace
