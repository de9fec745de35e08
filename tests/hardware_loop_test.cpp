// Tests of dcservo/hardware_loop.hpp (with hardware_interface.hpp and
// control_step.hpp): against an in-process board that quantises like the
// encoder sensor and holds each voltage for one period, the hardware loop
// commands exactly the voltages of the simulated ClosedLoop (the loop order
// of docs/model.md §4 is shared, not repeated); the watchdog stops with 0 V
// when the board goes silent or keeps reporting a fault, and rides through
// a single lost answer.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/hardware_loop.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo {
namespace {

/// The scenario's motor behind a HardwareInterface: counts = floor(θ/Δ) at
/// the read, each write holds v over one period. Can go silent or faulty.
class Board final : public HardwareInterface<double> {
 public:
  Board(const io::Scenario& sc)
      : motor_(sc.motor, sc.substeps, sc.integrator), ts_(sc.sample_time_s),
        count_rad_(EncoderSensor<double>(sc.sensor.encoder).count_size_rad()) {}
  EncoderReading read_encoder(std::int64_t) noexcept override {
    ++reads;
    EncoderReading r;
    if (silent_from >= 0 && reads > silent_from) return r;
    if (silent_once == reads) return r;
    r.status = HardwareStatus::ok;
    r.counts = std::int64_t(std::floor(motor_.state().angle_rad / count_rad_));
    r.faults = (fault_from >= 0 && reads > fault_from) || fault_once == reads ? kHardwareFaultDriver : 0u;
    return r;
  }
  HardwareStatus write_voltage(double v) noexcept override {
    writes.push_back(v);
    motor_.step(v, ts_);
    return HardwareStatus::ok;
  }
  long reads = 0, silent_from = -1, silent_once = -1, fault_from = -1, fault_once = -1;
  std::vector<double> writes;

 private:
  DcMotor<double> motor_;
  double ts_, count_rad_;
};

io::Scenario sine(const char* controller) {
  return io::load_scenario_string(std::string(R"(
name = "sine"
duration_s = 2.0
sample_time_s = 0.001
[plant]
preset = "qube-servo-2"
[sensor]
model = "encoder"
[reference]
type = "sine"
amplitude_rad = 1.5707963267948966
frequency_hz = 0.5
[[controller]]
)") + controller, "sine.toml");
}

HardwareLoopSettings<double> settings_of(const io::Scenario& sc) {
  HardwareLoopSettings<double> s;
  s.sample_time_s = sc.sample_time_s;
  s.counts_per_rev = sc.sensor.encoder.counts_per_rev;
  s.velocity_cutoff_rad_per_s = sc.sensor.encoder.velocity_cutoff_rad_per_s;
  s.voltage_limit_v = sc.motor.voltage_limit_v;
  s.silent_samples_max = 5;
  s.fault_samples_max = 4;
  return s;
}

class SameAsSimulation : public ::testing::TestWithParam<const char*> {};

TEST_P(SameAsSimulation, VoltagesEqualTheClosedLoopSampleBySample) {
  const io::Scenario sc = sine(GetParam());
  const io::ControllerResult sim = io::run_controller<double>(sc, 0);
  const std::vector<double>& v_sim = sim.trace.column("voltage_v");
  Board board(sc);
  HardwareLoop<double, AnyController<double>> loop(settings_of(sc), sc.reference,
                                                   io::make_controller<double>(sc.controllers[0]));
  for (std::size_t k = 0; k < v_sim.size(); ++k) {
    const HardwareSample<double> s = loop.step(board, 0);
    ASSERT_EQ(s.voltage_v, v_sim[k]) << "sample " << k;
    ASSERT_EQ(s.measured.angle_rad, sim.trace.column("theta_meas_rad")[k]) << "sample " << k;
  }
  EXPECT_EQ(loop.stop(), LoopStop::running);
}

INSTANTIATE_TEST_SUITE_P(Controllers, SameAsSimulation,
                         ::testing::Values("type = \"pid\"\nkp = 5.5\nki = 10.0\nkd = 0.25\n",
                                           "type = \"smc-adaptive\"\n"));

TEST(HardwareLoop, SilentBoardStopsWithZeroVoltsAfterTheLimit) {
  const io::Scenario sc = sine("type = \"pid\"\n");
  Board board(sc);
  board.silent_from = 100;
  HardwareLoop<double, AnyController<double>> loop(settings_of(sc), sc.reference,
                                                   io::make_controller<double>(sc.controllers[0]));
  for (int k = 0; k < 100; ++k) loop.step(board, 0);
  const double held = board.writes.back();
  ASSERT_NE(held, 0.0);
  for (int k = 0; k < 4; ++k) {
    const HardwareSample<double> s = loop.step(board, 0);
    EXPECT_EQ(s.reading.status, HardwareStatus::no_answer);
    EXPECT_EQ(s.voltage_v, held);  // the board keeps v(k−1); nothing written
    EXPECT_EQ(loop.stop(), LoopStop::running);
  }
  EXPECT_EQ(board.writes.size(), 100u);
  EXPECT_EQ(loop.step(board, 0).voltage_v, 0.0);  // the 5th silent sample trips the watchdog
  EXPECT_EQ(loop.stop(), LoopStop::hardware_silent);
  ASSERT_EQ(board.writes.size(), 101u);
  EXPECT_EQ(board.writes.back(), 0.0);
  loop.step(board, 0);
  EXPECT_EQ(board.writes.back(), 0.0);
}

TEST(HardwareLoop, OneLostAnswerIsRiddenThrough) {
  const io::Scenario sc = sine("type = \"smc-adaptive\"\n");
  Board board(sc);
  board.silent_once = 500;
  HardwareLoop<double, AnyController<double>> loop(settings_of(sc), sc.reference,
                                                   io::make_controller<double>(sc.controllers[0]));
  double sum_sq = 0;
  for (int k = 0; k < 2000; ++k) {
    const HardwareSample<double> s = loop.step(board, 0);
    sum_sq += std::pow(s.reference.angle_rad - s.measured.angle_rad, 2);
  }
  EXPECT_EQ(loop.stop(), LoopStop::running);
  EXPECT_EQ(board.writes.size(), 1999u);
  EXPECT_LT(std::sqrt(sum_sq / 2000) * 57.3, 10.0);
}

TEST(HardwareLoop, PersistentFaultStopsTransientDoesNot) {
  const io::Scenario sc = sine("type = \"pid\"\n");
  Board board(sc);
  board.fault_once = 10;
  board.fault_from = 50;
  HardwareLoop<double, AnyController<double>> loop(settings_of(sc), sc.reference,
                                                   io::make_controller<double>(sc.controllers[0]));
  for (int k = 0; k < 53; ++k) loop.step(board, 0);
  EXPECT_EQ(loop.stop(), LoopStop::running);
  loop.step(board, 0);  // 4th faulted sample in a row
  EXPECT_EQ(loop.stop(), LoopStop::hardware_fault);
  EXPECT_EQ(board.writes.back(), 0.0);
}

}  // namespace
}  // namespace dcservo
