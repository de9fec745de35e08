// dcservo/control_step.hpp — docs/model.md §4 steps 3–4, the part of one
// sample every loop shares (the simulated ClosedLoop, the hardware loop,
// the firmware):
//   3. evaluate the reference at t_k: θ_d, ω_d, ω̇_d
//   4. v_cmd(k) = controller(θ_m(k), ω_m(k), reference, v(k−1), Ts)
//      (step 2, the estimator update, happens inside the controller);
//      v(k) = clamp(v_cmd(k), ±V_max), non-finite → 0 + fault (voltage_limiter.hpp)
// Inputs: the controller (any type with `update(const ControlInput&)`), the
// reference and t_k [s] (or the reference sample at t_k, evaluated earlier:
// tabulate in reference.hpp), the measurement, the applied v(k−1) [V],
// Ts [s], V_max [V].
// Output: the reference sample, v_cmd and the applied voltage. noexcept, no heap.
#pragma once

#include "dcservo/control_input.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace dcservo {

template <typename Scalar>
struct ControlStep {
  ReferenceSample<Scalar> reference{};
  Scalar command_v = Scalar(0);
  LimitedVoltage<Scalar> applied{};
};

/// Step 4 alone, for a reference sample evaluated earlier (tabulate, reference.hpp).
template <typename Scalar, typename Controller>
[[nodiscard]] DCSERVO_ALWAYS_INLINE ControlStep<Scalar> control_step(Controller& controller,
                                                                   const ReferenceSample<Scalar>& reference,
                                               const Measurement<Scalar>& measured, Scalar previous_voltage_v,
                                               Scalar sample_time_s, Scalar voltage_limit_v) noexcept {
  ControlStep<Scalar> s;
  s.reference = reference;
  s.command_v =
      controller.update(ControlInput<Scalar>{measured, s.reference, previous_voltage_v, sample_time_s, voltage_limit_v});
  s.applied = limit_voltage(s.command_v, voltage_limit_v);
  return s;
}

template <typename Scalar, typename Controller>
[[nodiscard]] DCSERVO_ALWAYS_INLINE ControlStep<Scalar> control_step(Controller& controller,
                                                                   const Reference<Scalar>& reference,
                                               const Measurement<Scalar>& measured, Scalar t_s,
                                               Scalar previous_voltage_v, Scalar sample_time_s,
                                               Scalar voltage_limit_v) noexcept {
  return control_step(controller, reference.evaluate(t_s), measured, previous_voltage_v, sample_time_s,
                      voltage_limit_v);
}

}  // namespace dcservo
