// dcservo/driver.hpp — the motor driver (H-bridge) between the controller's
// limited command v(k) and the motor terminals (docs/model.md §4, "Driver").
//
//   1. PWM resolution (pwm_bits = n > 0): the command becomes a duty of
//      2^n − 1 steps of the supply, q = Δ·round(v/Δ), Δ = V_s/(2^n − 1)
//      (round half away from zero), then |q| ≤ V_s;  n = 0: q = v.
//   2. Deadband d: v_terminal = sign(q)·max(0, |q| − d).
//   3. Delay δ (delay_s, 0 ≤ δ < Ts): the new v_terminal reaches the motor δ
//      after the sampling instant; the previous one is held until then
//      (`step_through_delay`). δ is what the sample takes on a real board:
//      the board's answer and the host's command on the line, and parsing.
// Input: v(k), already within ±V_max (voltage_limiter.hpp), and V_s the
// supply, already resolved (the loader takes V_max when the key is absent).
// Output: the voltage on the motor from t_k + δ to t_{k+1} + δ. The controller
// and the estimator know only v(k). `current_limit_a` acts inside the plant's
// integration (dc_motor.hpp, current_limit.hpp): the driver holds |i| ≤ I_max
// by lowering the voltage it applies.
// Preconditions: V_s > 0 finite, d ≥ 0, 0 ≤ n ≤ 24.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "dcservo/inline.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct DriverParameters {
  /// V_s; inf in a scenario means "the voltage limit" (resolved by the loader).
  Scalar supply_voltage_v = std::numeric_limits<Scalar>::infinity();
  Scalar current_limit_a = std::numeric_limits<Scalar>::infinity();
  Scalar deadband_v = Scalar(0);
  int pwm_bits = 0;
  double delay_s = 0.0;
};

template <typename Scalar>
constexpr auto fields(FieldsOf<DriverParameters<Scalar>>) noexcept {
  using P = DriverParameters<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("supply_voltage_v", &P::supply_voltage_v, "V", r::positive_or_inf,
            "V_s: the driver's supply, the full scale of its PWM; default (inf): plant.voltage_limit_v. "
            "The controller's limit is min(voltage_limit_v, V_s)."),
      field("current_limit_a", &P::current_limit_a, "A", r::positive_or_inf,
            "I_max: the driver holds |i| ≤ I_max by lowering the voltage it applies (docs/model.md §4, Driver); inf: no limit."),
      field("deadband_v", &P::deadband_v, "V", r::nonnegative,
            "d: terminal voltage = sign(v)·max(0, |v| − d)."),
      field("pwm_bits", &P::pwm_bits, "bits", r::closed(0, 24),
            "PWM resolution n: the voltage is quantised to V_s/(2^n − 1) (8 bits: analogWrite's 255 steps); 0: continuous."),
      field("delay_s", &P::delay_s, "s", r::nonnegative,
            "δ: the new voltage reaches the motor δ after the sampling instant, the previous one held until then "
            "(a board's line and parsing time; below sample_time_s; docs/model.md §4, Driver)."),
  };
}
static_assert(lists_every_member<DriverParameters<double>>());

/// The voltage the driver puts on the motor for the limited command `v` (header comment).
template <typename Scalar>
[[nodiscard]] constexpr Scalar driver_terminal_voltage(Scalar v, const DriverParameters<Scalar>& d) noexcept {
  Scalar q = v;
  if (d.pwm_bits > 0) {
    const Scalar steps = Scalar((std::uint64_t(1) << d.pwm_bits) - 1);
    const Scalar step = d.supply_voltage_v / steps;
    q = step * std::round(v / step);
    if (q > d.supply_voltage_v) q = d.supply_voltage_v;
    if (q < -d.supply_voltage_v) q = -d.supply_voltage_v;
  }
  const Scalar magnitude = std::fabs(q) - d.deadband_v;
  if (!(magnitude > Scalar(0))) return Scalar(0);
  return q > Scalar(0) ? magnitude : -magnitude;
}

/// What the driver applied over one period split by its delay (`step_through_delay`).
template <typename Scalar>
struct DelayedStep {
  bool current_limited = false;  // the current limit held the current in either piece
  Scalar mean_terminal_v = Scalar(0);  // with a current limit: the mean applied voltage over the period
};

/// Advances `motor` over one period of `period_s` with the driver's delay `delay_s` (step 3 of the
/// header): `held_v` (the terminal voltage of the previous sample) for min(δ, period), then `new_v`
/// for the rest. δ = 0 is one step with `new_v`. Motor: a DcMotor (step, last_step_current_limited,
/// last_terminal_voltage_v); with exact ZOH it keeps the coefficients of both pieces' periods.
template <typename Motor, typename Scalar>
DCSERVO_ALWAYS_INLINE DelayedStep<Scalar> step_through_delay(Motor& motor, Scalar held_v, Scalar new_v,
                                                             Scalar period_s, double delay_s) noexcept {
  if (delay_s > 0.0) [[unlikely]] {
    const Scalar held_s = Scalar(delay_s) < period_s ? Scalar(delay_s) : period_s;
    motor.step(held_v, held_s);
    DelayedStep<Scalar> out;
    out.current_limited = motor.last_step_current_limited();
    Scalar applied = (out.current_limited ? motor.last_terminal_voltage_v() : held_v) * held_s;  // ∫v dt
    if (held_s < period_s) {
      motor.step(new_v, period_s - held_s);
      const bool limited = motor.last_step_current_limited();
      applied += (limited ? motor.last_terminal_voltage_v() : new_v) * (period_s - held_s);
      out.current_limited = out.current_limited || limited;
    }
    out.mean_terminal_v = applied / period_s;
    return out;
  }
  motor.step(new_v, period_s);
  return {motor.last_step_current_limited(), motor.last_terminal_voltage_v()};
}

}  // namespace dcservo
