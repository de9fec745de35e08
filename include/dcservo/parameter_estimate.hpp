// dcservo/parameter_estimate.hpp — the first-order model estimate θ̂ = [Â, B̂]
// (paper Eq. 7) that estimators produce and the sliding mode laws consume.
//
// Â [1/s], B̂ [rad/s² per V] of ω̇ + A ω = B v (Eq. 3). `b_for_control`
// is B̂ projected to [b_min, b_max] (docs/model.md §5 guard), the value a control
// law may divide by. BBounds is the one place that holds those bounds: the
// estimator's keys b_min, b_max ([controller.estimator]); the robust estimator
// is handed the same pair for its projection of B̂ itself.
// Precondition: 0 < b_min ≤ b_max (b_max may be +inf).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct ParameterEstimate {
  Scalar a_hat_per_s = Scalar(1);
  Scalar b_hat = Scalar(100);
};

/// B̂'s bounds [b_min, b_max] [rad/(s²·V)].
template <typename Scalar>
struct BBounds {
  Scalar b_min = Scalar(1);
  Scalar b_max = std::numeric_limits<Scalar>::infinity();
};

template <typename Scalar>
constexpr auto fields(FieldsOf<BBounds<Scalar>>) noexcept {
  using P = BBounds<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("b_min", &P::b_min, "rad/(s²·V)", r::positive,
            "B̂ used by the law is projected to ≥ b_min (robust: also B̂ itself)."),
      field("b_max", &P::b_max, "rad/(s²·V)", r::positive_or_inf,
            "B̂ used by the law is projected to ≤ b_max (robust: also B̂ itself)."),
  };
}
static_assert(lists_every_member<BBounds<double>>());

template <typename Scalar>
constexpr Violation relations(const BBounds<Scalar>& p) noexcept {
  if (!(p.b_max >= p.b_min))
    return {"b_max", double(p.b_max), {double(p.b_min), ranges::kInf, false, false}, "b_max must be ≥ b_min"};
  return {};
}

/// B̂ projected onto [b_min, b_max] (non-finite B̂ gives b_min).
template <typename Scalar>
[[nodiscard]] constexpr Scalar project_b(Scalar b, const BBounds<Scalar>& bounds) noexcept {
  if (!(b == b)) return bounds.b_min;  // NaN
  return std::min(std::max(b, bounds.b_min), bounds.b_max);
}

}  // namespace dcservo
