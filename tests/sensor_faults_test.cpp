// Fault injection (sensor_faults.hpp) in the closed loop (closed_loop.hpp):
// for each kind the applied voltage stays finite and within ±V_max, every
// faulty sample is counted, and tracking recovers afterwards.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/sensor_faults.hpp"

using namespace dcservo;

namespace {

std::string scenario(const std::string& sensor_extra, const std::string& faults, const std::string& schedule = "") {
  return R"(duration_s = 4.0
[plant]
attachment = "none"
)" + schedule + R"(
[sensor]
model = "encoder"
)" + sensor_extra + faults + R"(
[reference]
type = "sine"
[[controller]]
type = "smc-adaptive"
name = "smc-adaptive-robust"
[controller.estimator]
method = "robust"
[[controller]]
type = "smc-fixed"
name = "smc-fixed-robust"
[controller.estimator]
method = "robust"
[[controller]]
type = "smc-adaptive"
name = "smc-adaptive-paper"
[[controller]]
type = "pid"
[[controller]]
type = "lqr"
)";
}

struct Check {
  std::uint64_t faulty_samples;
  double fault_end_s;
};

void check_run(const std::string& text, const Check& expect, const char* label) {
  const io::Scenario sc = io::load_scenario_string(text, label);
  const io::ScenarioResult res = io::run_scenario(sc);
  const io::Scenario clean_sc = io::load_scenario_string(scenario("", ""), "clean");
  const io::ScenarioResult clean = io::run_scenario(clean_sc);
  for (std::size_t n = 0; n < res.controllers.size(); ++n) {
    const auto& c = res.controllers[n];
    const auto& v = c.trace.column("voltage_v");
    const auto& flags = c.trace.column("faults");
    const auto& t = c.trace.column("t_s");
    for (std::size_t k = 0; k < v.size(); ++k) {
      ASSERT_TRUE(std::isfinite(v[k])) << label << " " << c.spec.name << " k " << k;
      ASSERT_LE(std::abs(v[k]), 5.0) << label << " " << c.spec.name << " k " << k;
    }
    EXPECT_EQ(c.figures.fault_count, expect.faulty_samples) << label << " " << c.spec.name;
    // the flagged samples are the fault's own: none after it ends, and as many before as it lasts
    std::uint64_t flagged_before_end = 0;
    for (std::size_t k = 0; k < flags.size(); ++k) {
      if (flags[k] == 0.0) continue;
      ASSERT_LT(t[k], expect.fault_end_s - 1e-9) << label << " " << c.spec.name << ": flag after the fault at k " << k;
      ++flagged_before_end;
    }
    EXPECT_EQ(flagged_before_end, expect.faulty_samples) << label << " " << c.spec.name;
    // recovery: over the last second the error is close to the fault-free run's
    const auto& e = c.trace.column("true_error_deg");
    const auto& e0 = clean.controllers[n].trace.column("true_error_deg");
    double sum = 0, sum0 = 0;
    for (std::size_t k = e.size() - 1000; k < e.size(); ++k) { sum += e[k] * e[k]; sum0 += e0[k] * e0[k]; }
    const double rms = std::sqrt(sum / 1000), rms0 = std::sqrt(sum0 / 1000);
    EXPECT_LT(rms, 2.0 * rms0 + 1.0) << label << " " << c.spec.name << " rms " << rms << " clean " << rms0;
  }
}

}  // namespace

TEST(SensorFaults, NanSamples) {
  check_run(scenario("", "[[sensor.fault]]\nat_s = 1.0\nduration_s = 0.02\nkind = \"nan\"\n"), {20, 1.02}, "nan");
}
TEST(SensorFaults, PlusInfAngle) {
  check_run(scenario("", "[[sensor.fault]]\nat_s = 1.0\nduration_s = 0.005\nkind = \"inf\"\nsignal = \"angle\"\n"), {5, 1.005}, "inf");
}
TEST(SensorFaults, MinusInfVelocity) {
  check_run(scenario("", "[[sensor.fault]]\nat_s = 1.0\nkind = \"-inf\"\nsignal = \"velocity\"\n"), {1, 1.001}, "-inf");
}
TEST(SensorFaults, StuckSensor) {
  check_run(scenario("", "[[sensor.fault]]\nat_s = 1.0\nduration_s = 0.05\nkind = \"stuck\"\n"), {50, 1.05}, "stuck");
}
TEST(SensorFaults, EncoderGlitch) {
  check_run(scenario("", "[[sensor.fault]]\nat_s = 1.0\nkind = \"glitch\"\nglitch_counts = 300\n"), {1, 1.001}, "glitch");
}
TEST(SensorFaults, VoltageLimitDrop) {
  const std::string text = scenario("", "", "[[plant.schedule]]\nat_s = 1.0\nvoltage_limit_v = 2.0\n");
  const io::ScenarioResult res = io::run_scenario(io::load_scenario_string(text, "drop"));
  for (const auto& c : res.controllers) {
    const auto& v = c.trace.column("voltage_v");
    for (std::size_t k = 0; k < v.size(); ++k) {
      ASSERT_TRUE(std::isfinite(v[k]));
      ASSERT_LE(std::abs(v[k]), k >= 1000 ? 2.0 : 5.0) << c.spec.name << " k " << k;
    }
    EXPECT_EQ(c.figures.fault_count, 1u) << c.spec.name;
    EXPECT_EQ(std::uint32_t(c.trace.column("faults")[1000]), std::uint32_t(kFaultVoltageLimitDrop));
  }
}
TEST(SensorFaults, SampleTimeJitter) {
  const std::string text = scenario("jitter_s = 0.0002\njitter_seed = 3\n", "");
  const io::ScenarioResult res = io::run_scenario(io::load_scenario_string(text, "jitter"));
  for (const auto& c : res.controllers) {
    const auto& period = c.trace.column("period_s");
    double lo = 1, hi = 0, sum = 0;
    for (double p : period) { lo = std::min(lo, p); hi = std::max(hi, p); sum += p; }
    EXPECT_GE(lo, 1e-3 - 4e-4 - 1e-12);
    EXPECT_LE(hi, 1e-3 + 4e-4 + 1e-12);
    EXPECT_GT(hi - lo, 2e-4) << "jitter must actually vary the period";
    EXPECT_NEAR(sum, 4.0, 4e-4) << "jitter, not drift";
    EXPECT_EQ(c.figures.fault_count, period.size() - 1) << "every jittered sample is flagged";
    if (c.spec.type() != io::ControllerType::lqr) {
      EXPECT_LT(c.figures.rms_error_deg, 5.0) << c.spec.name;
    }
  }
}

// Without faults the injector passes the measurement through and still
// flags a non-finite value (a diverged plant), so the guard and the
// fault count see it.
TEST(SensorFaults, InjectorWithoutFaultsFlagsOnlyNonFiniteValues) {
  SensorFaultInjector<double> inj;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Measurement<double> finite{0.5, -2.0};
  const auto out = inj.apply(0, finite);
  EXPECT_EQ(out.faults, 0u);
  EXPECT_EQ(out.measurement.angle_rad, 0.5);
  EXPECT_EQ(out.measurement.velocity_rad_per_s, -2.0);
  for (const Measurement<double> bad : {Measurement<double>{nan, 1.0}, Measurement<double>{1.0, inf},
                                        Measurement<double>{-inf, nan}})
    EXPECT_EQ(inj.apply(1, bad).faults, std::uint32_t(kFaultNonFiniteMeasurement));
}

TEST(SensorFaults, InjectorUnit) {
  const SensorFault faults[] = {{2, 2, SensorFaultKind::stuck}, {5, 1, SensorFaultKind::glitch, FaultSignal::both, 0.5},
                                {6, 1, SensorFaultKind::nan, FaultSignal::velocity}};
  SensorFaultInjector<double> inj(faults);
  MeasurementGuard<double> guard;
  for (std::uint64_t k = 0; k < 8; ++k) {
    const Measurement<double> m{double(k), 10.0 + k};
    const auto out = inj.apply(k, m);
    const auto g = guard.apply(out.measurement);
    EXPECT_TRUE(std::isfinite(g.angle_rad) && std::isfinite(g.velocity_rad_per_s));
    switch (k) {
      case 2: case 3:
        EXPECT_EQ(out.measurement.angle_rad, 1.0);
        EXPECT_EQ(out.faults, std::uint32_t(kFaultStuckMeasurement));
        break;
      case 5: EXPECT_EQ(out.measurement.angle_rad, 5.5); EXPECT_EQ(out.faults, std::uint32_t(kFaultGlitchMeasurement)); break;
      case 6:
        EXPECT_TRUE(std::isnan(out.measurement.velocity_rad_per_s));
        EXPECT_EQ(g.velocity_rad_per_s, 15.0) << "guard holds the last finite value";
        EXPECT_EQ(out.faults, std::uint32_t(kFaultNonFiniteMeasurement));
        break;
      default: EXPECT_EQ(out.faults, 0u); EXPECT_EQ(out.measurement.angle_rad, double(k));
    }
  }
}
