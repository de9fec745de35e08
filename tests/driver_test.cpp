// Tests of driver.hpp (docs/model.md §4, Driver): the deadband and the PWM
// quantisation exactly as defined; in a run the terminal voltage is the
// driver's function of v(k) at every sample, the plant is driven by it (a
// deadband over V_max leaves the motor at rest), the controller's limit is
// min(V_max, supply), and the CSV has voltage_terminal_v only with a driver or a gear;
// a current limit holds |i| ≤ I_max over a whole run, the samples where it acts
// record the lower voltage the driver applied, and a run mostly at the limit warns;
// a delay δ shifts the plant's response by δ (exact ZOH: from rest, the delayed
// run at t_k is the undelayed response at t_k − δ), a run with it equals the
// voltages it recorded replayed through that delay, and δ ≥ Ts is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/run/run_warnings.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;
using namespace dcservo::io;

TEST(Driver, DeadbandRemovesItsWidthAndKeepsTheSign) {
  DriverParameters<double> d;
  d.supply_voltage_v = 12.0;
  d.deadband_v = 0.5;
  EXPECT_EQ(driver_terminal_voltage(2.0, d), 1.5);
  EXPECT_EQ(driver_terminal_voltage(-2.0, d), -1.5);
  EXPECT_EQ(driver_terminal_voltage(0.5, d), 0.0);
  EXPECT_EQ(driver_terminal_voltage(-0.3, d), 0.0);
  EXPECT_EQ(driver_terminal_voltage(0.0, d), 0.0);
}

TEST(Driver, PwmQuantisesToSupplyOverTwoToTheBitsMinusOne) {
  DriverParameters<double> d;
  d.supply_voltage_v = 12.0;
  d.pwm_bits = 8;
  const double step = 12.0 / 255.0;
  for (double v = -12.0; v <= 12.0; v += 0.0137) {
    const double q = driver_terminal_voltage(v, d);
    const double n = q / step;
    EXPECT_NEAR(n, std::round(n), 1e-9) << v;        // on the grid
    EXPECT_LE(std::abs(q - v), 0.5 * step + 1e-12) << v;  // the nearest grid point
    EXPECT_LE(std::abs(q), 12.0);
  }
  EXPECT_EQ(driver_terminal_voltage(5.0, d), step * 106.0);  // 5/step = 106.25
  EXPECT_EQ(driver_terminal_voltage(12.0, d), 12.0);
  d.pwm_bits = 0;
  EXPECT_EQ(driver_terminal_voltage(0.123456789, d), 0.123456789);
}

const char* kBase =
    "duration_s = 1.0\n[reference]\ntype = \"sine\"\namplitude_rad = 1.0\nfrequency_hz = 1.0\n"
    "[[controller]]\ntype = \"pid\"\n";

TEST(Driver, RunDrivesThePlantWithTheTerminalVoltage) {
  const Scenario sc = load_scenario_string(std::string(kBase) +
                                               "[driver]\nsupply_voltage_v = 4.0\ndeadband_v = 0.3\npwm_bits = 6\n",
                                           "driver");
  EXPECT_EQ(sc.motor.voltage_limit_v, 4.0);  // min(5 V, supply)
  const ControllerResult r = run_controller<double>(sc, 0, true);
  const auto& v = r.trace.column("voltage_v");
  const auto& vt = r.trace.column("voltage_terminal_v");
  std::size_t moved = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(vt[k], driver_terminal_voltage(v[k], sc.driver)) << k;
    EXPECT_LE(std::abs(v[k]), 4.0);
    moved += vt[k] != v[k];
  }
  EXPECT_GT(moved, v.size() / 2);
  // A deadband wider than V_max: nothing reaches the motor, which stays at rest.
  const Scenario dead = load_scenario_string(std::string(kBase) + "[driver]\ndeadband_v = 6.0\n", "dead");
  const ControllerResult d = run_controller<double>(dead, 0, true);
  for (double x : d.trace.column("theta_rad")) ASSERT_EQ(x, 0.0);
  EXPECT_EQ(d.figures.energy_electrical_j, 0.0);
}

TEST(Driver, ACurrentLimitHoldsTheCurrentOverARunAndWarnsWhenItActsOften) {
  // PID on a 3 Hz sine against viscous friction of 1e-3 N·m·s/rad draws about 0.5 A; the driver allows 0.1 A.
  const std::string base =
      "duration_s = 1.0\n[reference]\ntype = \"sine\"\namplitude_rad = 1.0\nfrequency_hz = 3.0\n"
      "[[controller]]\ntype = \"pid\"\n[plant]\nviscous_friction_nm_s_per_rad = 1e-3\n";
  const Scenario sc = load_scenario_string(base + "[driver]\ncurrent_limit_a = 0.1\n", "limit");
  EXPECT_EQ(sc.integrator, Integrator::exact_zoh);
  const ControllerResult r = run_controller<double>(sc, 0, true);
  const auto& i = r.trace.column("current_a");
  const auto& v = r.trace.column("voltage_v");
  const auto& vt = r.trace.column("voltage_terminal_v");
  std::size_t lowered = 0;
  for (std::size_t k = 0; k < i.size(); ++k) {
    ASSERT_LE(std::abs(i[k]), 0.1 * (1.0 + 1e-12)) << k;
    lowered += vt[k] != v[k];
  }
  EXPECT_GT(r.current_limit_fraction, 0.1);
  EXPECT_EQ(double(lowered) / double(i.size()), r.current_limit_fraction);  // the held samples, and only they
  bool warned = false;
  for (const auto& w : controller_warnings(r, sc)) warned = warned || w.code == "current-limit";
  EXPECT_TRUE(warned);
  // The same plant without the limit draws more than the limit: the limit is what held it.
  const ControllerResult f = run_controller<double>(load_scenario_string(base + "[driver]\n", "free"), 0, true);
  double peak = 0.0;
  for (double x : f.trace.column("current_a")) peak = std::max(peak, std::abs(x));
  EXPECT_GT(peak, 0.3);
  EXPECT_EQ(f.current_limit_fraction, 0.0);
}

std::string header_of(const Scenario& sc) {
  const ScenarioResult r = run_scenario(sc, true);
  std::ostringstream s;
  write_csv(s, r.controllers[0].trace, sc.has_terminal_voltage());
  const std::string text = s.str();
  return text.substr(0, text.find('\n'));
}

TEST(Driver, CsvHasTheTerminalVoltageOnlyWithADriverOrAGear) {
  const std::string plain = header_of(load_scenario_string(kBase, "plain"));
  EXPECT_EQ(plain.find("voltage_terminal_v"), std::string::npos);
  EXPECT_NE(plain.find("voltage_cmd_v,voltage_v,e1_rad"), std::string::npos);
  const std::string driver = header_of(load_scenario_string(std::string(kBase) + "[driver]\n", "driver"));
  EXPECT_NE(driver.find("voltage_cmd_v,voltage_v,voltage_terminal_v,e1_rad"), std::string::npos);
  const std::string gear = header_of(load_scenario_string(std::string(kBase) + "[plant]\ngear_ratio = 5.0\n", "gear"));
  EXPECT_NE(gear.find("voltage_terminal_v"), std::string::npos);
}

TEST(Driver, ADelayShiftsTheResponseByItsLength) {
  const MotorParameters<double> p{};
  const double ts = 0.002, delay = 0.0007, v = 3.0;
  DcMotor<double> delayed(p, 10, Integrator::exact_zoh, EnergyTerms::electrical);
  delayed.prepare(ts);
  double held = 0.0;  // at rest before t = 0
  for (int k = 1; k <= 40; ++k) {
    step_through_delay(delayed, held, v, ts, delay);
    held = v;
    DcMotor<double> direct(p, 10, Integrator::exact_zoh, EnergyTerms::electrical);
    direct.step(v, double(k) * ts - delay);  // exact for any period: v from δ to t_k
    const MotorState<double>& a = delayed.state();
    const MotorState<double>& b = direct.state();
    ASSERT_NEAR(a.angle_rad, b.angle_rad, 1e-9 * std::abs(b.angle_rad) + 1e-15) << k;
    ASSERT_NEAR(a.velocity_rad_per_s, b.velocity_rad_per_s, 1e-9 * std::abs(b.velocity_rad_per_s)) << k;
    ASSERT_NEAR(a.current_a, b.current_a, 1e-9 * std::abs(b.current_a)) << k;
  }
  // δ = 0 is one plain step.
  DcMotor<double> plain(p, 10, Integrator::exact_zoh, EnergyTerms::electrical), zero(plain);
  plain.step(v, ts);
  step_through_delay(zero, 1.0, v, ts, 0.0);
  EXPECT_EQ(zero.state().angle_rad, plain.state().angle_rad);
}

TEST(Driver, ARunWithADelayIsItsVoltagesReplayedThroughTheDelay) {
  const std::string pwm = "[driver]\nsupply_voltage_v = 12.0\npwm_bits = 8\n";
  const Scenario sc = load_scenario_string(std::string(kBase) + pwm + "delay_s = 0.0004\n", "delayed");
  const ControllerResult r = run_controller<double>(sc, 0, true);
  const auto& vt = r.trace.column("voltage_terminal_v");
  const auto& theta = r.trace.column("theta_rad");
  DcMotor<double> motor(sc.motor, sc.substeps, sc.integrator, EnergyTerms::electrical);
  double held = 0.0;
  for (std::size_t k = 0; k + 1 < vt.size(); ++k) {
    motor.step(held, sc.driver.delay_s);  // the previous sample's voltage until t_k + δ
    motor.step(vt[k], sc.sample_time_s - sc.driver.delay_s);
    held = vt[k];
    ASSERT_EQ(motor.state().angle_rad, theta[k + 1]) << k;
  }
  // The delay is felt: the same scenario without it tracks differently.
  const ControllerResult undelayed = run_controller<double>(load_scenario_string(std::string(kBase) + pwm, "now"), 0, true);
  EXPECT_NE(undelayed.figures.rms_error_deg, r.figures.rms_error_deg);
}

TEST(Driver, ADelayOfASamplePeriodOrMoreIsRefused) {
  std::string message;
  try {
    (void)load_scenario_string("sample_time_s = 0.002\n" + std::string(kBase) + "[driver]\ndelay_s = 0.002\n", "late.toml");
  } catch (const ConfigError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("driver.delay_s"), std::string::npos) << message;
  EXPECT_NE(message.find("[0, 0.002)"), std::string::npos) << message;
  EXPECT_NO_THROW((void)load_scenario_string("sample_time_s = 0.002\n" + std::string(kBase) + "[driver]\ndelay_s = 0.0019\n", "ok.toml"));
  for (const char* bad : {"nan", "inf", "-0.001"})
    EXPECT_THROW((void)load_scenario_string(std::string(kBase) + "[driver]\ndelay_s = " + bad + "\n", "bad.toml"), ConfigError)
        << bad;
}

TEST(Driver, ACurrentLimitInEitherPieceOfADelayedSampleIsCountedAndAveraged) {
  // The held voltage drives the current into the limit; the new one (0 V) does not.
  const MotorParameters<double> p{};
  for (const Integrator integrator : {Integrator::exact_zoh, Integrator::rk4}) {
    DcMotor<double> motor(p, 10, integrator);
    motor.set_current_limit(0.3);
    const double ts = 2e-3, delay = 1.3e-3;
    for (int k = 0; k < 5; ++k) (void)step_through_delay(motor, 10.0, 10.0, ts, delay);  // into the limit
    const double energy_before = motor.energy().electrical_j;
    const DelayedStep<double> s = step_through_delay(motor, 10.0, 0.0, ts, delay);
    EXPECT_TRUE(s.current_limited);
    // Mean of what was applied: below 10 V while held (the limit lowers it), 0 V after.
    EXPECT_GT(s.mean_terminal_v, 0.0);
    EXPECT_LT(s.mean_terminal_v, 10.0 * delay / ts);
    EXPECT_GT(motor.energy().electrical_j, energy_before);
  }
}

TEST(Driver, ADelayMustEndInsideTheShortestJitteredPeriod) {
  const std::string base = "sample_time_s = 0.002\n" + std::string(kBase);
  std::string message;
  try {
    (void)load_scenario_string(base + "[driver]\ndelay_s = 0.0015\n[sensor]\njitter_s = 0.0003\n", "jitter.toml");
  } catch (const ConfigError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("driver.delay_s"), std::string::npos) << message;
  EXPECT_NE(message.find("[0, 0.0014)"), std::string::npos) << message;
  EXPECT_NO_THROW((void)load_scenario_string(base + "[driver]\ndelay_s = 0.0013\n[sensor]\njitter_s = 0.0003\n", "ok.toml"));
}

}  // namespace
