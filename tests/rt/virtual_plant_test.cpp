// Tests of src/rt/virtual_plant.hpp, the plant the virtual boards serve (the
// serial virtual motor, the simulated Arduino): its voltage goes through the
// scenario's [driver] exactly as in the closed loop (driver.hpp), its delay
// included for a virtual motor (ServedDelay::scenario), left to the board's
// own timing for the simulated Arduino (ServedDelay::board).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "rt/virtual_plant.hpp"

namespace dcservo {
namespace {

constexpr const char* kBase = R"(
name = "virtual plant"
duration_s = 0.2
sample_time_s = 0.002
[plant]
preset = "qube-servo-2"
[reference]
type = "step"
amplitude_rad = 1.0
[[controller]]
type = "pid"
)";

io::Scenario scenario(const std::string& extra) { return io::load_scenario_string(kBase + extra, "plant.toml"); }

// The voltages of a slow sweep across many PWM steps, and the state after each step.
template <typename Step>
std::vector<double> angles(Step&& step) {
  std::vector<double> out;
  for (int k = 0; k < 100; ++k) out.push_back(step(2.0 * std::sin(0.05 * k) + 0.013 * k));
  return out;
}

TEST(VirtualPlant, StepsThroughTheScenariosDriverAsTheClosedLoopDoes) {
  const io::Scenario sc = scenario("[driver]\nsupply_voltage_v = 12.0\npwm_bits = 8\ndeadband_v = 0.3\n");
  ASSERT_TRUE(sc.has_driver);
  rt::VirtualPlant plant(sc, sc.sample_time_s, rt::ServedDelay::scenario);
  plant.start();
  DcMotor<double> motor(sc.motor, sc.substeps, Integrator::exact_zoh, EnergyTerms::electrical);
  configure_plant(motor, sc.loop_settings());
  motor.prepare(sc.sample_time_s);
  DcMotor<double> without(motor);
  const auto served = angles([&](double v) { plant.step(v); return plant.state().angle_rad; });
  const auto driven = angles([&](double v) {
    motor.step(driver_terminal_voltage(v, sc.driver), sc.sample_time_s);
    return motor.state().angle_rad;
  });
  const auto raw = angles([&](double v) { without.step(v, sc.sample_time_s); return without.state().angle_rad; });
  for (std::size_t k = 0; k < served.size(); ++k) ASSERT_EQ(served[k], driven[k]) << k;
  EXPECT_NE(served.back(), raw.back());  // the driver makes a difference here
}

TEST(VirtualPlant, WithoutADriverTheVoltageIsTheCommand) {
  const io::Scenario sc = scenario("");
  ASSERT_FALSE(sc.has_driver);
  rt::VirtualPlant plant(sc, sc.sample_time_s, rt::ServedDelay::scenario);
  plant.start();
  DcMotor<double> motor(sc.motor, sc.substeps, Integrator::exact_zoh, EnergyTerms::electrical);
  configure_plant(motor, sc.loop_settings());
  motor.prepare(sc.sample_time_s);
  const auto served = angles([&](double v) { plant.step(v); return plant.state().angle_rad; });
  const auto direct = angles([&](double v) { motor.step(v, sc.sample_time_s); return motor.state().angle_rad; });
  for (std::size_t k = 0; k < served.size(); ++k) ASSERT_EQ(served[k], direct[k]) << k;
}

TEST(VirtualPlant, ServesTheDriversDelayAsTheClosedLoopDoesUnlessABoardTimesIt) {
  const io::Scenario sc = scenario("[driver]\nsupply_voltage_v = 12.0\npwm_bits = 8\ndelay_s = 0.0011\n");
  const io::ControllerResult run = io::run_controller<double>(sc, 0, true);
  const auto& v = run.trace.column("voltage_v");
  const auto& theta = run.trace.column("theta_rad");
  rt::VirtualPlant served(sc, sc.sample_time_s, rt::ServedDelay::scenario);
  rt::VirtualPlant boarded(sc, sc.sample_time_s, rt::ServedDelay::board);
  served.start();
  boarded.start();
  DcMotor<double> undelayed(sc.motor, sc.substeps, Integrator::exact_zoh, EnergyTerms::electrical);
  configure_plant(undelayed, sc.loop_settings());
  undelayed.prepare(sc.sample_time_s);
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    served.step(v[k]);
    boarded.step(v[k]);
    undelayed.step(driver_terminal_voltage(v[k], sc.driver), sc.sample_time_s);
    ASSERT_EQ(served.state().angle_rad, theta[k + 1]) << k;  // the run's own plant, bit for bit
    ASSERT_EQ(boarded.state().angle_rad, undelayed.state().angle_rad) << k;
  }
  EXPECT_NE(served.state().angle_rad, boarded.state().angle_rad);
}

}  // namespace
}  // namespace dcservo
