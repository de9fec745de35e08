// dcservo/control_input.hpp — the inputs every controller's `update` takes at
// sample k, and the internal signals it exposes afterwards.
//
// Inputs: measurement θ_m(k), ω_m(k); reference θ_d, ω_d, ω̇_d at t_k; the
// voltage v(k−1) actually applied over the previous period (clamped, never the
// command; 0 at k = 0); the sample time Ts [s] of the period that just ended;
// the voltage limit V_max [V] in force at t_k (the loop's clamp, which a
// schedule may change; +∞ when the caller clamps nothing), which PID's
// anti-windup reads.
// Signals not defined for a controller are NaN (e.g. ρ for PID).
#pragma once

#include <limits>

#include "dcservo/measurement.hpp"
#include "dcservo/reference.hpp"

namespace dcservo {

template <typename Scalar>
struct ControlInput {
  Measurement<Scalar> measurement{};
  ReferenceSample<Scalar> reference{};
  Scalar previous_voltage_v = Scalar(0);
  Scalar sample_time_s = Scalar(1e-3);
  Scalar voltage_limit_v = std::numeric_limits<Scalar>::infinity();
};

template <typename Scalar>
struct ControllerSignals {
  static constexpr Scalar kUndefined = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar e1_rad = kUndefined;            // e₁ = θ_d − θ_m
  Scalar e2_rad_per_s = kUndefined;      // e₂ = ω_d − ω_m
  Scalar sigma = kUndefined;             // σ = e₂ + c e₁
  Scalar rho = kUndefined;               // ρ
  Scalar a_hat_per_s = kUndefined;       // Â
  Scalar b_hat = kUndefined;             // B̂ as estimated (before projection)
  Scalar d_hat_rad_per_s2 = kUndefined;  // d̂ (robust estimator only)
};

}  // namespace dcservo
