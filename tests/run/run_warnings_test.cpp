// Tests of run_warnings.hpp: each warning fires past its threshold and not
// below it (estimate-off at the paper report's health bound, voltage-saturation
// and current-limit at 10 % of the samples, gain-on-bound for a tuned gain on
// its search bound); `dcservo run` prints them on stderr and writes them into
// summary.json only when there are some (a PID with k_p = −50 saturates; the
// paper case writes no "warnings" key).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "dcservo/run/results_writer.hpp"
#include "dcservo/run/run_warnings.hpp"
#include "dcservo/lab/tuning.hpp"

#include "test_files.hpp"

namespace {

using namespace dcservo::io;
namespace fs = std::filesystem;

ControllerResult smc(double a_error_pct, double b_error_pct, double saturation) {
  ControllerResult c;
  c.spec.name = "smc-adaptive";
  c.figures.has_estimates = true;
  c.figures.final_a_error_pct = a_error_pct;
  c.figures.final_b_error_pct = b_error_pct;
  c.figures.saturation_fraction = saturation;
  return c;
}

TEST(RunWarnings, EstimateOffPastTheReportsHealthBound) {
  const Scenario s;
  const double bound = HealthBounds::estimate_error_pct;
  EXPECT_TRUE(controller_warnings(smc(bound, -bound, 0.0), s).empty());
  const auto b = controller_warnings(smc(10.0, 96.4, 0.0), s);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].code, "estimate-off");
  EXPECT_EQ(b[0].controller, "smc-adaptive");
  EXPECT_NE(b[0].message.find("(96.4 %)"), std::string::npos) << b[0].message;
  ASSERT_EQ(controller_warnings(smc(bound * 1.01, 0.0, 0.0), s).size(), 1u);
  ASSERT_EQ(controller_warnings(smc(std::nan(""), 0.0, 0.0), s).size(), 1u);  // a NaN estimate is off too
  ControllerResult pid = smc(500.0, 500.0, 0.0);
  pid.figures.has_estimates = false;  // no estimator: nothing to be off
  EXPECT_TRUE(controller_warnings(pid, s).empty());
}

TEST(RunWarnings, SaturationAboveTenPercentOfTheSamples) {
  const Scenario s;
  EXPECT_TRUE(controller_warnings(smc(0, 0, kSaturationWarningFraction), s).empty());
  const auto w = controller_warnings(smc(0, 0, 0.997), s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, "voltage-saturation");
  EXPECT_NE(w[0].message.find("99.7 %"), std::string::npos) << w[0].message;
  EXPECT_DOUBLE_EQ(kSaturationWarningFraction, HealthBounds::saturation_pct / 100.0);
}

TEST(RunWarnings, CurrentLimitAboveTenPercentOfTheSamples) {
  EXPECT_FALSE(current_limit_warning("pid", kCurrentLimitWarningFraction).has_value());
  EXPECT_FALSE(current_limit_warning("pid", 0.0).has_value());
  const auto w = current_limit_warning("pid", 0.25);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->code, "current-limit");
  EXPECT_EQ(w->controller, "pid");
}

TEST(RunWarnings, JsonAndStderrLines) {
  const std::vector<RunWarning> w{{"voltage-saturation", "pid", "m"}};
  EXPECT_EQ(warnings_json(w), nlohmann::json::parse(R"([{"code":"voltage-saturation","controller":"pid","message":"m"}])"));
  std::ostringstream err;
  print_warnings(w, err);
  EXPECT_EQ(err.str(), "warning: pid: m\n");
  ScenarioResult quiet;
  quiet.controllers = {smc(1, 1, 0)};
  EXPECT_FALSE(summary_json(quiet).contains("warnings"));
  ScenarioResult loud;
  loud.controllers = {smc(1, 1, 0.5)};
  EXPECT_EQ(summary_json(loud).at("warnings").size(), 1u);
}

TEST(RunWarnings, TunedGainOnItsSearchBound) {
  TuningResult r;
  ControllerTuning c;
  c.name = "pid";
  c.type = ControllerType::pid;
  c.bounds = {{"kp", 0.1, 100.0}, {"ki", 0.1, 1000.0}, {"kd", 0.001, 10.0}};
  c.tuned.gains = {5.0, 1000.0, 0.001};
  c.tuned.feasible = true;
  r.controllers = {c};
  const auto w = gain_bound_warnings(r);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].code, "gain-on-bound");
  EXPECT_NE(w[0].message.find("ki"), std::string::npos);
  EXPECT_NE(w[0].message.find("upper"), std::string::npos);
  EXPECT_NE(w[1].message.find("lower"), std::string::npos);
  EXPECT_EQ(tuning_json(r).at("warnings").size(), 2u);
  r.controllers[0].tuned.gains = {5.0, 50.0, 0.2};
  EXPECT_TRUE(gain_bound_warnings(r).empty());
  EXPECT_FALSE(tuning_json(r).contains("warnings"));
  r.controllers[0].tuned.gains = {5.0, 1000.0, 0.2};
  r.controllers[0].kept_input = true;  // the bounds were widened to the input gains
  EXPECT_TRUE(gain_bound_warnings(r).empty());
}

TEST(RunWarnings, RunPrintsThemAndSummaryHoldsThemOnlyWhenThereAreSome) {
  const fs::path dir = dcservo::test::fresh_test_folder("run_warnings_test");
  const fs::path bad = dir / "bad.toml";
  std::ofstream(bad) << "name = \"negative kp\"\nduration_s = 0.5\n[[controller]]\ntype = \"pid\"\nname = \"pid\"\n"
                        "kp = -50.0\n";
  const auto r = dcservo::test::run_cli("run " + bad.string() + " --out " + (dir / "bad").string() + " --quiet", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: pid: the voltage is saturated"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(dcservo::test::read(dir / "bad" / "summary.json"));
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_EQ(j["warnings"][0]["code"], "voltage-saturation");

  const std::string paper = std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/case-2-2.toml";
  const auto p = dcservo::test::run_cli("run " + paper + " --out " + (dir / "paper").string() + " --quiet", dir);
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(p.err.find("warning"), std::string::npos) << p.err;
  EXPECT_FALSE(nlohmann::json::parse(dcservo::test::read(dir / "paper" / "summary.json")).contains("warnings"));
}

}  // namespace
