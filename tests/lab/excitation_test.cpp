// Tests of excitation.hpp: the PRBS stays within ±amplitude and switches only
// on bit boundaries, the angle guard keeps the run near its range, the same
// seed gives the same log and another seed another, the multisine's peak is
// the amplitude, options out of range are refused, and a [driver]'s delay
// acts on the excited plant as in the closed loop.
#include <gtest/gtest.h>
#include "dcservo/scenario/scenario_limits.hpp"

#include <algorithm>
#include <cmath>

#include "dcservo/os/config_error.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"

namespace {

using namespace dcservo::io;

Scenario lab() {
  return load_scenario_string("name = \"lab\"\n[plant]\nattachment = \"disk\"\n[sensor]\nmodel = \"encoder\"\n"
                              "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n", "lab");
}

TEST(Excitation, PrbsWithinAmplitudeSwitchingOnBitsAndAngleInRange) {
  ExcitationOptions o;
  o.duration_s = 5.0;
  o.amplitude_v = 2.0;
  o.bit_period_s = 0.02;
  o.angle_range_rad = 3.0;
  const MotorLog log = excite(lab(), o);
  ASSERT_EQ(log.size(), 5000u);
  ASSERT_TRUE(log.counts_per_rev.has_value());
  int switches = 0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    EXPECT_EQ(std::abs(log.voltage_v[k]), 2.0);
    if (k > 0 && log.voltage_v[k] != log.voltage_v[k - 1]) ++switches;
  }
  EXPECT_GT(switches, 50);
  const auto [lo, hi] = std::minmax_element(log.angle_rad.begin(), log.angle_rad.end());
  // The guard turns the voltage; the rotor then stops within ω²/(2 B a) ≤ (2B/A)²/(2·2B) = 2B/A² ≈ 4.8 rad
  // at most (A ω adds to the braking, so in practice much less).
  EXPECT_GT(*lo, -3.0 - 2.0);
  EXPECT_LT(*hi, 3.0 + 2.0);
}

TEST(Excitation, SameSeedSameLogOtherSeedOtherLog) {
  ExcitationOptions o;
  o.duration_s = 1.0;
  const MotorLog a = excite(lab(), o), b = excite(lab(), o);
  o.seed = 2;
  const MotorLog c = excite(lab(), o);
  EXPECT_EQ(a.voltage_v, b.voltage_v);
  EXPECT_EQ(a.angle_rad, b.angle_rad);
  EXPECT_NE(a.voltage_v, c.voltage_v);
}

TEST(Excitation, MultisinePeakIsTheAmplitude) {
  ExcitationOptions o;
  o.signal = ExcitationSignal::multisine;
  o.duration_s = 2.0;
  o.amplitude_v = 3.0;
  const MotorLog log = excite(lab(), o);
  double peak = 0.0;
  for (double v : log.voltage_v) peak = std::max(peak, std::abs(v));
  EXPECT_NEAR(peak, 3.0, 1e-9);
}

TEST(Excitation, OptionsOutOfRangeAreRefused) {
  ExcitationOptions o;
  o.amplitude_v = 6.0;  // above V_max = 5
  EXPECT_THROW((void)excite(lab(), o), ConfigError);
  try {
    (void)excite(lab(), o);
  } catch (const ConfigError& e) {  // names the scenario, numbers as short text
    EXPECT_EQ(std::string(e.what()), "lab: key '--amplitude-v': = 6 V (allowed: ≤ the plant's voltage_limit_v, 5 V)");
  }
  o = {};
  o.duration_s = 0.05;
  EXPECT_THROW((void)excite(lab(), o), ConfigError);
}


TEST(Excitation, TheSampleBoundOfRunApplies) {
  ExcitationOptions o;
  o.duration_s = 1e7;  // 10^10 samples at 1 ms
  try {
    check_excitation(lab(), o);
    FAIL() << "no refusal";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--duration-s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allowed: at most 20000000 samples"), std::string::npos) << e.what();
  }
  // The same bound as `dcservo run --max-samples`, refused before any sample is simulated.
  const Scenario sc = lab();
  set_max_samples(1000);
  o.duration_s = 2.0;
  EXPECT_THROW((void)excite(sc, o), ConfigError);
  o.duration_s = 0.5;
  EXPECT_EQ(excite(sc, o).size(), 500u);
  set_max_samples(kDefaultMaxSamples);
}
TEST(Excitation, TheDriversDelayActsOnThePlantAsInTheClosedLoop) {
  const Scenario sc = load_scenario_string("name = \"delayed\"\nsample_time_s = 0.002\n[driver]\ndelay_s = 0.0007\n"
                                           "[[controller]]\ntype = \"pid\"\n", "delayed");
  ExcitationOptions o;
  o.duration_s = 0.5;
  o.amplitude_v = 2.0;
  o.bit_period_s = 0.01;
  const MotorLog log = excite(sc, o);
  const dcservo::LoopSettings<double> settings = sc.loop_settings();
  dcservo::DcMotor<double> motor(settings.motor, settings.substeps, settings.integrator);
  dcservo::configure_plant(motor, settings);
  motor.reset({});
  double held = 0.0;
  for (std::size_t k = 0; k + 1 < log.size(); ++k) {
    const double terminal = dcservo::driver_terminal_voltage(log.voltage_v[k], sc.driver);
    motor.step(held, sc.driver.delay_s);  // the previous sample's voltage until t_k + δ
    motor.step(terminal, sc.sample_time_s - sc.driver.delay_s);
    held = terminal;
    ASSERT_EQ(motor.state().angle_rad, log.angle_rad[k + 1]) << k;  // the ideal sensor reads the true angle
  }
}

}  // namespace
