// dcservo/parameter_estimate.hpp — the first-order model estimate θ̂ = [Â, B̂]
// (paper Eq. 7) that estimators produce and the sliding mode laws consume.
//
// Â [1/s], B̂ [rad/s² per V] of ω̇ + A ω = B v (Eq. 3). `b_for_control`
// is B̂ projected to B̂ ≥ b_min (docs/model.md §5 guard), the value a control law
// may divide by. Precondition: b_min > 0.
#pragma once

#include <algorithm>
#include <cmath>

namespace dcservo {

template <typename Scalar>
struct ParameterEstimate {
  Scalar a_per_s = Scalar(1);
  Scalar b = Scalar(100);
};

/// B̂ projected onto [b_min, b_max] (non-finite B̂ gives b_min).
template <typename Scalar>
[[nodiscard]] constexpr Scalar project_b(Scalar b, Scalar b_min, Scalar b_max) noexcept {
  if (!(b == b)) return b_min;  // NaN
  return std::min(std::max(b, b_min), b_max);
}

}  // namespace dcservo
