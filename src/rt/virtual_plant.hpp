// src/rt/virtual_plant.hpp — the plant a virtual board serves: the
// scenario's DC motor (docs/model.md §1, exact ZOH when linear, RK4 with
// substeps under Coulomb friction; its drivetrain and the driver's current
// limit as in the closed loop), its schedule of plant changes timed from
// the start, and the encoder of docs/model.md §2 (the scenario's counts/rev
// and noise; an `ideal` scenario is read through the default encoder).
//
// step(v) integrates one step_s with v held, through the scenario's
// `[driver]` when it has one (driver.hpp: PWM steps, deadband; the current
// limit acts inside the plant); time_s() = steps·step_s. The driver's
// delay_s is served as the closed loop does (the previous voltage for δ,
// then v) with ServedDelay::scenario: a virtual motor stands in for a board
// with that delay. ServedDelay::board leaves it out: the simulated Arduino's
// own timing delays its voltage. With
// step_s = Ts this is the virtual motor's period; the simulated Arduino
// (firmware/arduino/simavr) steps it in a fraction of Ts and drives its
// encoder pins from true_counts() = floor(θ/Δ), Δ = 2π/counts_per_rev.
// latch_counts() samples the scenario's encoder (noise included) at the
// current state, rounded to counts; an encoder on the motor shaft reads the
// rotor side (θ_m/N), which differs from θ_l inside a play or a twist.
#pragma once

#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dcservo/closed_loop.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/scenario/scenario.hpp"

namespace dcservo::rt {

/// The scenario's encoder with its counts per output turn (a motor-side mount: N times its own).
inline EncoderParameters<double> output_encoder(const io::Scenario& sc) {
  EncoderParameters<double> e = sc.sensor.encoder;
  e.counts_per_rev = sc.counts_per_output_rev();
  return e;
}

/// Who delays the voltage: the plant, by the scenario's `[driver] delay_s`, or the board that steps it.
enum class ServedDelay { scenario, board };

class VirtualPlant {
 public:
  VirtualPlant(const io::Scenario& sc, double step_s, ServedDelay delay)
      : sc_(sc), step_s_(step_s), delay_s_(delay == ServedDelay::scenario && sc.has_driver ? sc.driver.delay_s : 0.0),
        motor_(sc.motor, substeps_for(sc, step_s), Integrator::exact_zoh, EnergyTerms::electrical),
        encoder_(output_encoder(sc)) {
    assert(delay == ServedDelay::board || step_s == sc.sample_time_s);  // the delay splits a whole period
    configure_plant(motor_, sc.loop_settings());
    motor_.prepare(step_s_);
  }
  /// Back to the scenario's initial plant, at rest, t = 0.
  void start() noexcept {
    motor_.set_parameters(sc_.motor);
    motor_.reset();
    encoder_.reset();
    next_change_ = 0;
    steps_ = 0;
    held_v_ = 0.0;
  }
  /// One step_s with voltage_v held, then the schedule's changes due by the new time.
  void step(double voltage_v) noexcept {
    const double terminal = sc_.has_driver ? driver_terminal_voltage(voltage_v, sc_.driver) : voltage_v;
    step_through_delay(motor_, held_v_, terminal, step_s_, delay_s_);
    held_v_ = terminal;
    ++steps_;
    const double t = time_s();
    while (next_change_ < sc_.schedule.size() && sc_.schedule[next_change_].at_s <= t + 1e-9 * sc_.sample_time_s)
      motor_.set_parameters(sc_.schedule[next_change_++].parameters);
  }
  [[nodiscard]] double time_s() const noexcept { return double(steps_) * step_s_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] const MotorState<double>& state() const noexcept { return motor_.state(); }
  [[nodiscard]] double count_size_rad() const noexcept { return encoder_.count_size_rad(); }
  /// Counts per output turn (N times the encoder's own on a motor-side mount).
  [[nodiscard]] int counts_per_rev() const noexcept { return sc_.counts_per_output_rev(); }
  /// floor(θ/Δ): the counts an ideal quadrature encoder has produced at the true angle.
  [[nodiscard]] std::int64_t true_counts() const noexcept {
    return std::int64_t(std::floor(motor_.sensed_state(on_motor_side()).angle_rad / encoder_.count_size_rad()));
  }
  /// The scenario's encoder sampled now (docs/model.md §2), in counts.
  [[nodiscard]] std::int64_t latch_counts() noexcept {
    const double angle = encoder_.sample(motor_.sensed_state(on_motor_side()), sc_.sample_time_s).angle_rad;
    return std::int64_t(std::llround(angle / encoder_.count_size_rad()));
  }

 private:
  [[nodiscard]] bool on_motor_side() const noexcept { return sc_.sensor.mount == io::SensorMount::motor; }
  static int substeps_for(const io::Scenario& sc, double step_s) {
    const double n = std::ceil(double(sc.substeps) * step_s / sc.sample_time_s);
    return n < 1 ? 1 : int(n);
  }
  const io::Scenario& sc_;
  double step_s_;
  double delay_s_;
  DcMotor<double> motor_;
  EncoderSensor<double> encoder_;
  std::size_t next_change_ = 0;
  std::uint64_t steps_ = 0;
  double held_v_ = 0.0;  // the terminal voltage of the previous step, held over the delay
};

}  // namespace dcservo::rt
