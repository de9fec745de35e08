// dcservo/hardware_loop.hpp — one sample of the loop of docs/model.md §4
// against hardware (no simulator), and its watchdog (docs/model.md §14).
//
// Sample k (t_k = k·Ts, timing kept by the caller):
//   1. read the encoder (HardwareInterface) by the caller's deadline;
//      θ_m = counts·2π/counts_per_rev, ω_m from θ_m by the encoder filter
//      ω_c s/(s + ω_c) (encoder_sensor.hpp) over the time since the last answer
//   2.–4. control_step.hpp: estimator (inside the controller), reference,
//      v(k) = clamp(v_cmd, ±V_max)
//   5. write v(k); the board holds it over [t_k, t_{k+1})
// Without an answer by the deadline the controller is not updated and the
// board keeps v(k−1) (the sample is flagged no_answer). The watchdog stops
// the loop when `silent_samples_max` samples in a row had no answer or
// `fault_samples_max` in a row carried board faults or a limiter fault:
// it writes 0 V and `stop()` tells why; every later `step` writes 0 V.
// Controller: any type with update/signals (AnyController, or one concrete
// controller on a microcontroller). noexcept, allocation-free.
#pragma once

#include <cstdint>

#include "dcservo/control_step.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/hardware_interface.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {

template <typename Scalar>
struct HardwareLoopSettings {
  double sample_time_s = 1e-3;
  int counts_per_rev = 2048;
  Scalar velocity_cutoff_rad_per_s = Scalar(50);
  Scalar voltage_limit_v = Scalar(5);
  int silent_samples_max = 10;
  int fault_samples_max = 10;
};

enum class LoopStop : std::uint8_t { running, hardware_silent, hardware_fault };

/// Everything known about sample k of a hardware run.
template <typename Scalar>
struct HardwareSample {
  std::uint64_t k = 0;
  double time_s = 0;
  EncoderReading reading{};
  Measurement<Scalar> measured{};
  ReferenceSample<Scalar> reference{};
  Scalar command_v = Scalar(0), voltage_v = Scalar(0);
  bool saturated = false;
  std::uint32_t faults = kFaultNone;  // limiter flags (sample_record.hpp)
  ControllerSignals<Scalar> signals{};
};

template <typename Scalar, typename Controller>
class HardwareLoop {
 public:
  HardwareLoop(const HardwareLoopSettings<Scalar>& settings, const Reference<Scalar>& reference,
               const Controller& controller) noexcept
      : settings_(settings), reference_(reference), controller_(controller), derivative_(settings.velocity_cutoff_rad_per_s) {
    reset();
  }

  void reset() noexcept {
    controller_.reset();
    derivative_.reset();
    k_ = 0;
    last_answer_k_ = 0;
    has_answer_ = false;
    silent_ = faulted_ = 0;
    previous_voltage_ = Scalar(0);
    measured_ = {};
    stop_ = LoopStop::running;
  }

  /// Sample k = sample_index(); the reading must come by deadline_ns.
  HardwareSample<Scalar> step(HardwareInterface<Scalar>& hardware, std::int64_t deadline_ns) noexcept {
    const double ts = settings_.sample_time_s;
    HardwareSample<Scalar> s;
    s.k = k_;
    s.time_s = double(k_) * ts;
    if (stop_ != LoopStop::running) {
      hardware.write_voltage(Scalar(0));
      ++k_;
      return s;
    }
    s.reading = hardware.read_encoder(deadline_ns);
    if (s.reading.status == HardwareStatus::ok) {
      const Scalar count_rad = Scalar(6.283185307179586) / Scalar(settings_.counts_per_rev);  // as encoder_sensor.hpp
      const Scalar angle = count_rad * Scalar(s.reading.counts);
      const std::uint64_t elapsed = has_answer_ ? k_ - last_answer_k_ : 1;
      measured_ = {angle, derivative_.update(angle, Scalar(double(elapsed) * ts))};
      has_answer_ = true;
      last_answer_k_ = k_;
      silent_ = 0;
      const ControlStep<Scalar> c = control_step(controller_, reference_, measured_, Scalar(s.time_s),
                                                 previous_voltage_, Scalar(ts), settings_.voltage_limit_v);
      s.reference = c.reference;
      s.command_v = c.command_v;
      s.saturated = c.applied.saturated;
      s.faults = (c.applied.non_finite_command ? kFaultNonFiniteCommand : 0u) |
                 (c.applied.bad_limit ? kFaultBadVoltageLimit : 0u);
      faulted_ = (s.reading.faults != kHardwareFaultNone || s.faults != kFaultNone) ? faulted_ + 1 : 0;
      previous_voltage_ = c.applied.voltage_v;
      hardware.write_voltage(previous_voltage_);
    } else {
      ++silent_;
      s.reference = reference_.evaluate(Scalar(s.time_s));
      s.command_v = previous_voltage_;
    }
    s.measured = measured_;
    s.signals = controller_.signals();
    if (silent_ >= settings_.silent_samples_max) stop_ = LoopStop::hardware_silent;
    if (faulted_ >= settings_.fault_samples_max) stop_ = LoopStop::hardware_fault;
    if (stop_ != LoopStop::running) {
      previous_voltage_ = Scalar(0);
      hardware.write_voltage(Scalar(0));
    }
    s.voltage_v = previous_voltage_;  // what the board holds over this sample
    ++k_;
    return s;
  }

  [[nodiscard]] LoopStop stop() const noexcept { return stop_; }
  [[nodiscard]] std::uint64_t sample_index() const noexcept { return k_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }
  [[nodiscard]] const HardwareLoopSettings<Scalar>& settings() const noexcept { return settings_; }

 private:
  HardwareLoopSettings<Scalar> settings_;
  Reference<Scalar> reference_;
  Controller controller_;
  FilteredDerivative<Scalar> derivative_;
  std::uint64_t k_ = 0, last_answer_k_ = 0;
  bool has_answer_ = false;
  int silent_ = 0, faulted_ = 0;
  Scalar previous_voltage_ = Scalar(0);
  Measurement<Scalar> measured_{};
  LoopStop stop_ = LoopStop::running;
};

}  // namespace dcservo
