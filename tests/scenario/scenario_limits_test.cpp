// Load-time limits (src/scenario/scenario_limits.cpp), divergence (divergence.hpp),
// exact ZOH without overflow, and the small text fixes: each case is a
// scenario the loader used to accept (or a message it used to garble).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "dcservo/dc_motor.hpp"
#include "dcservo/divergence.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_limits.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/run/text_table.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo;
using namespace dcservo::io;

/// The ConfigError message for a scenario text, or "" if it loads.
std::string refusal(const std::string& text) {
  try {
    (void)load_scenario_string(text, "t.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(ScenarioLimits, NamesMapOneToOneToFiles) {
  const std::string m = refusal(
      "[[controller]]\ntype = \"pid\"\nname = \"fast pid\"\n"
      "[[controller]]\ntype = \"lqr\"\nname = \"fast_pid\"\n");
  EXPECT_TRUE(has(m, "t.toml:6:")) << m;
  EXPECT_TRUE(has(m, "'fast_pid' (line 6)") && has(m, "'fast pid' (line 3)")) << m;
  EXPECT_TRUE(has(m, "fast_pid.csv")) << m;
  EXPECT_NE(refusal("[[controller]]\ntype = \"pid\"\nname = \"fast/pid\"\n[[controller]]\ntype = \"pid\"\nname = \"fast pid\"\n"), "");
  EXPECT_NE(refusal("[[controller]]\ntype = \"pid\"\nname = \"é\"\n[[controller]]\ntype = \"pid\"\nname = \"ü\"\n"), "");
  EXPECT_NE(refusal("[[controller]]\ntype = \"pid\"\nname = \"PID\"\n[[controller]]\ntype = \"pid\"\n"), "")
      << "case-insensitive file systems";
  EXPECT_EQ(refusal("[[controller]]\ntype = \"pid\"\nname = \"a\"\n[[controller]]\ntype = \"pid\"\nname = \"b\"\n"), "");
  const std::string long_name(300, 'x');
  EXPECT_TRUE(has(refusal("[[controller]]\ntype = \"pid\"\nname = \"" + long_name + "\"\n"), "255 bytes"));
  EXPECT_EQ(refusal("[[controller]]\ntype = \"pid\"\nname = \"" + std::string(251, 'x') + "\"\n"), "");
}

TEST(ScenarioLimits, DefaultNamesAreLinearAndDistinct) {
  constexpr int kCount = 20000;  // quadratic naming took minutes at this size
  std::string text = "duration_s = 0.001\n";
  for (int n = 0; n < kCount; ++n) text += "[[controller]]\ntype = \"pid\"\n";
  const Scenario sc = load_scenario_string(text, "many.toml");
  ASSERT_EQ(sc.controllers.size(), std::size_t(kCount));
  EXPECT_EQ(sc.controllers[0].name, "pid");
  EXPECT_EQ(sc.controllers[1].name, "pid-2");
  EXPECT_EQ(sc.controllers[kCount - 1].name, "pid-" + std::to_string(kCount));
  // An explicit name that a default would take is skipped, as before.
  const Scenario mixed = load_scenario_string(
      "[[controller]]\ntype = \"pid\"\nname = \"pid-2\"\n[[controller]]\ntype = \"pid\"\n[[controller]]\ntype = \"pid\"\n", "m");
  EXPECT_EQ(mixed.controllers[1].name, "pid");
  EXPECT_EQ(mixed.controllers[2].name, "pid-3");
}

TEST(ScenarioLimits, RunSizeIsBounded) {
  const std::string big = "duration_s = 1e6\n[[controller]]\ntype = \"pid\"\n[[controller]]\ntype = \"lqr\"\n";
  const std::string m = refusal(big);
  EXPECT_TRUE(has(m, "1e+09 samples × 2 controller(s)") && has(m, "--max-samples")) << m;
  EXPECT_TRUE(has(refusal("duration_s = 1e6\nsample_time_s = 1e-15\n[[controller]]\ntype = \"pid\"\n"), "--max-samples"))
      << "duration/Ts beyond 2^64 is refused, not wrapped to 0 samples";
  set_max_samples(3'000'000'000ull);
  EXPECT_EQ(refusal(big), "");
  set_max_samples(kDefaultMaxSamples);
}

TEST(ScenarioLimits, ScenarioFileMustBeARegularFileOfBoundedSize) {
  const fs::path dir = fs::temp_directory_path() / ("dcservo-limits-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto message = [](const std::string& path) {
    try {
      (void)load_scenario_file(path);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_TRUE(has(message(dir.string()), "is a folder")) << message(dir.string());
  EXPECT_TRUE(has(message("/dev/zero"), "not a regular file"));
  const fs::path huge = dir / "huge.toml";
  std::ofstream(huge).close();
  fs::resize_file(huge, kMaxScenarioFileBytes + 1);  // sparse: no disk used
  EXPECT_TRUE(has(message(huge.string()), "bytes (allowed: at most 16777216)")) << message(huge.string());
  fs::remove_all(dir);
}

TEST(ScenarioLimits, DerivedQuantitiesMustBeFiniteAndPositive) {
  const std::string m = refusal("[plant]\nhub_radius_m = 1e200\n[[controller]]\ntype = \"pid\"\n");
  EXPECT_TRUE(has(m, "total inertia")) << m;
}

// Every member in its range, yet A of Eq. 4 overflows: relations() of MotorParameters refuses it,
// through the same check() the loader and DcMotor's assertion use.
TEST(ScenarioLimits, DerivedAOfEquation4MustBeFinite) {
  const std::string m = refusal("[plant]\nresistance_ohm = 1e-307\n[[controller]]\ntype = \"pid\"\n");
  EXPECT_TRUE(has(m, "derived A") && has(m, "value inf")) << m;
  EXPECT_EQ(refusal("[plant]\nresistance_ohm = 1e-300\n[[controller]]\ntype = \"pid\"\nkp = 0.0\nki = 0.0\nkd = 0.0\n"), "");
}

TEST(ScenarioLimits, ScheduleEntryAtTheEndIsRefused) {
  const std::string m = refusal("duration_s = 2.0\n[[plant.schedule]]\nat_s = 2.0\nload_torque_nm = 0.01\n[[controller]]\ntype = \"pid\"\n");
  EXPECT_TRUE(has(m, "t.toml:3:") && has(m, "at or beyond duration_s")) << m;
  EXPECT_EQ(refusal("duration_s = 2.0\n[[plant.schedule]]\nat_s = 1.999\nload_torque_nm = 0.01\n[[controller]]\ntype = \"pid\"\n"), "");
}

// The coupled electrical–mechanical mode: r·h ≤ 2.5 holds, RK4 is still unstable.
TEST(ScenarioLimits, StabilityFromTheEigenvaluesNamesTheSubstepsThatWork) {
  const std::string plant = "duration_s = 0.2\nintegrator = \"rk4\"\n[plant]\nrotor_inertia_kgm2 = 1e-9\nhub_mass_kg = 0.0\n"
                            "torque_constant_nm_per_a = 3.0\nbackemf_constant_v_s_per_rad = 3.0\n";
  const std::string m = refusal(plant + "[[controller]]\ntype = \"pid\"\n");
  ASSERT_TRUE(has(m, "eigenvalue of modulus")) << m;
  const auto at = m.find("substeps ≥ ") + std::string("substeps ≥ ").size();
  const int need = std::stoi(m.substr(at));
  ASSERT_GT(need, 10);
  EXPECT_NE(refusal("substeps = " + std::to_string(need - 1) + "\n" + plant + "[[controller]]\ntype = \"pid\"\n"), "");
  const Scenario ok = load_scenario_string("substeps = " + std::to_string(need) + "\n" + plant + "[[controller]]\ntype = \"pid\"\n", "ok");
  const ScenarioResult r = run_scenario(ok);
  EXPECT_FALSE(r.diverged());
  for (double v : r.controllers[0].trace.column("current_a")) ASSERT_TRUE(std::isfinite(v));
}

TEST(ScenarioLimits, ExactZohStaysExactForLargeRoverLTimesTs) {
  MotorParameters<double> p;
  p.inductance_h = 1e-6;  // R/L·Ts = 8400 at 1 ms: e^{R/L·Ts} overflows
  p.coulomb_friction_nm = 0.0;
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.prepare(1e-3);
  ASSERT_TRUE(motor.uses_exact_zoh());
  const double v = 2.0;
  for (int k = 0; k < 5000; ++k) motor.step(v, 1e-3);
  // Steady state: ω = k_t v / (k_t k_m + R b), i = b ω / k_t.
  const double w = p.torque_constant_nm_per_a * v /
                   (p.torque_constant_nm_per_a * p.backemf_constant_v_s_per_rad + p.resistance_ohm * p.viscous_friction_nm_s_per_rad);
  EXPECT_NEAR(motor.state().velocity_rad_per_s, w, 1e-9 * w);
  // Energy balance holds to rounding (5000 steps) with the doubled-up Gramians.
  const auto& e = motor.energy();
  const double balance = e.electrical_j - e.resistive_j - e.friction_j - e.load_j - motor.stored_energy_j();
  EXPECT_NEAR(balance, 0.0, 1e-8 * e.electrical_j);
}

TEST(Divergence, NonFiniteStateStopsTheRunAndKeepsItsData) {
  Scenario sc = load_scenario_string("duration_s = 1.0\nintegrator = \"rk4\"\n[[controller]]\ntype = \"pid\"\n", "d");
  sc.substeps = 1;  // RK4 at r·h = 7.2: validate() refuses this, the runner must still not report success
  const ScenarioResult r = run_scenario(sc);
  const ControllerResult& c = r.controllers[0];
  ASSERT_TRUE(c.diverged_at_s.has_value());
  EXPECT_TRUE(r.diverged());
  EXPECT_LT(c.figures.samples, 1000u);
  EXPECT_EQ(c.trace.size(), c.figures.samples);
  EXPECT_LE(*c.diverged_at_s, c.trace.column("t_s").back());
  EXPECT_FALSE(std::isfinite(c.trace.column("current_a").back() * 0.0 + 1.0) &&
               std::abs(c.trace.column("theta_rad").back()) < kDivergedErrorRad);
}

TEST(Divergence, ErrorBeyondTheBoundIsReportedAtItsFirstSample) {
  const Scenario sc = load_scenario_string(
      "duration_s = 0.5\n[reference]\ntype = \"ramp\"\nslope_rad_per_s = 1000.0\n[[controller]]\ntype = \"pid\"\n", "d");
  const ScenarioResult r = run_scenario(sc);
  const ControllerResult& c = r.controllers[0];
  ASSERT_TRUE(c.diverged_at_s.has_value());
  EXPECT_EQ(c.figures.samples, 500u) << "the run goes on to the end";
  const auto& t = c.trace.column("t_s");
  const auto& ref = c.trace.column("theta_ref_rad");
  const auto& theta = c.trace.column("theta_rad");
  std::size_t first = 0;
  while (std::abs(ref[first] - theta[first]) <= kDivergedErrorRad) ++first;
  EXPECT_DOUBLE_EQ(*c.diverged_at_s, t[first]);
  // An ordinary scenario does not diverge.
  EXPECT_FALSE(run_scenario(load_scenario_string("duration_s = 0.5\n[[controller]]\ntype = \"pid\"\n", "ok")).diverged());
}

TEST(SmallOnes, MessagesAndTables) {
  MotorParameters<double> p;
  p.inductance_h = 1e-300;
  EXPECT_GT(DcMotor<double>::min_stable_substeps(p, 1e-3), 0) << "no integer overflow in the message";
  EXPECT_EQ(fixed(std::nan(""), 3), "—");
  EXPECT_EQ(fixed(-std::nan(""), 3), "—");
  EXPECT_DOUBLE_EQ(std::stod(fixed(1e60, 3)), 1e60);
  EXPECT_DOUBLE_EQ(std::stod(fixed(-3.5e200, 3)), -3.5e200);
  EXPECT_EQ(fixed(1.23456, 3), "1.235");
  EXPECT_EQ(safe_text("red\x1b[31m"), "red\\x1B[31m");
  EXPECT_EQ(safe_text("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(safe_text("bad\xff"), "bad\\xFF");
  EXPECT_EQ(safe_text("c1\xc2\x9b"), "c1\\xC2\\x9B");
}

TEST(SmallOnes, ProcessArgumentsReachTheProgramVerbatim) {
  const std::string evil = "x'; touch PWNED; echo '";
  EXPECT_EQ(run_process({"test", evil, "=", evil}), 0);
  EXPECT_EQ(run_process({"test", evil, "=", "x"}), 1);
  EXPECT_THROW((void)run_process({"/no/such/program"}), std::runtime_error);
  EXPECT_EQ(run_process({"sh", "-c", "test \"$DCSERVO_X\" = 'a b'"}, {"DCSERVO_X=a b"}), 0);
}
