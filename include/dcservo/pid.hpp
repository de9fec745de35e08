// dcservo/pid.hpp — PID position controller (paper Eq. 33, Table 3; docs/model.md §7).
//
//   I(k) = I(k−1) + e₁(k)·Ts,   v_cmd(k) = k_p e₁(k) + k_d e₂(k) + k_i I(k)
// with e₁ = θ_d − θ_m, e₂ = ω_d − ω_m. Optional anti-windup (off in the paper
// cases) by conditional integration: when the output with the new integral
// would exceed ±V_max and e₁ drives it further out, the integral keeps its
// previous value. V_max is the input's voltage_limit_v, the limit in force at
// this sample (control_input.hpp), so a scheduled change of the plant's limit
// moves the anti-windup with the clamp; with +∞ (no limit given) it never acts.
// Preconditions: finite gains (any sign is accepted, as in Drake's PID).
#pragma once

#include <cassert>
#include <cmath>

#include "dcservo/control_input.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct PidParameters {
  Scalar kp = Scalar(5.5);
  Scalar ki = Scalar(10);
  Scalar kd = Scalar(0.25);
  bool anti_windup = false;
};

template <typename Scalar>
constexpr auto fields(FieldsOf<PidParameters<Scalar>>) noexcept {
  using P = PidParameters<Scalar>;
  return std::tuple{
      field("kp", &P::kp, "V/rad", ranges::real, "Proportional gain k_p."),
      field("ki", &P::ki, "V/(rad·s)", ranges::real, "Integral gain k_i."),
      field("kd", &P::kd, "V·s/rad", ranges::real, "Derivative gain k_d."),
      field("anti_windup", &P::anti_windup, "", ranges::real, "Conditional integration at the voltage limit."),
  };
}
static_assert(lists_every_member<PidParameters<double>>());

template <typename Scalar>
class PidController {
 public:
  PidController() = default;
  explicit PidController(const PidParameters<Scalar>& p) noexcept : parameters_(p) { assert(check(p).ok()); }

  void reset() noexcept { integral_ = Scalar(0); signals_ = {}; }

  [[nodiscard]] Scalar update(const ControlInput<Scalar>& in) noexcept {
    const Scalar e1 = in.reference.angle_rad - in.measurement.angle_rad;
    const Scalar e2 = in.reference.velocity_rad_per_s - in.measurement.velocity_rad_per_s;
    signals_.e1_rad = e1;
    signals_.e2_rad_per_s = e2;
    if (!std::isfinite(e1) || !std::isfinite(e2)) return e1 + e2;  // non-finite: caller faults
    const auto& p = parameters_;
    Scalar integral = integral_ + e1 * in.sample_time_s;
    Scalar v = p.kp * e1 + p.kd * e2 + p.ki * integral;
    if (p.anti_windup && std::abs(v) > in.voltage_limit_v && v * e1 * p.ki > Scalar(0)) {
      integral = integral_;
      v = p.kp * e1 + p.kd * e2 + p.ki * integral;
    }
    integral_ = integral;
    return v;
  }
  [[nodiscard]] Scalar integral() const noexcept { return integral_; }
  [[nodiscard]] const ControllerSignals<Scalar>& signals() const noexcept { return signals_; }
  [[nodiscard]] const PidParameters<Scalar>& parameters() const noexcept { return parameters_; }

 private:
  PidParameters<Scalar> parameters_{};
  Scalar integral_ = Scalar(0);
  ControllerSignals<Scalar> signals_{};
};

}  // namespace dcservo
