// dcservo/divergence.hpp — the one definition of a diverged run (docs/scenario.md, "Divergence").
//
// A run diverges at the first sample k where
//   - the plant state θ, ω, i after the step is not finite, or
//   - the tracking error |θ_d(t_k) − θ(t_k)| exceeds kDivergedErrorRad
//     (100 rad ≈ 5730° ≈ 16 turns: far beyond any controller that works;
//     the paper's cases stay below 0.1 rad).
// The runner reports the first such time t_k. A non-finite state stops the
// run there (every sample recorded so far is kept); past the error bound the
// run goes on to the end, so its figures stay finite and comparable.
// Inputs: the sample's record and the plant state after its step.
// noexcept, no allocation.
#pragma once

#include <cmath>

#include "dcservo/all_finite.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {

inline constexpr double kDivergedErrorRad = 100.0;

enum class Divergence { none, error_bound, non_finite };

/// How sample `r` (with the plant state `after` its step) counts for divergence.
template <typename Scalar>
[[nodiscard]] DCSERVO_ALWAYS_INLINE Divergence divergence(const SampleRecord<Scalar>& r, const MotorState<Scalar>& after) noexcept {
  if (!all_finite(double(after.angle_rad), double(after.velocity_rad_per_s), double(after.current_a)))
    return Divergence::non_finite;
  const double error = double(r.theta_ref_rad) - double(r.theta_rad);
  return std::abs(error) <= kDivergedErrorRad ? Divergence::none : Divergence::error_bound;
}

}  // namespace dcservo
