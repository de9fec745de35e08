// dcservo/self_tuning.hpp — the self-tuning rule for the switching gain ρ
// (paper Table 1, Eqs. 31–32; docs/model.md §6).
//
//   D(k) = ω̇_d(k) + Â(k)·ω_m(k)                      (Eq. 31)
//   ρ(k) = (1 + r)·|D(k)| + α/2;  ρ(k) ← ρ_min if ρ(k) < ρ_min   (Eq. 32, Table 1)
// Inputs: ω̇_d [rad/s²], Â [1/s], ω_m [rad/s]. Output: ρ [rad/s²].
// Preconditions: r ≥ 0, α ≥ 0, ρ_min ≥ 0 (the paper takes r ∈ (0, 1)).
#pragma once

#include <cmath>

#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct SelfTuningParameters {
  Scalar increase_ratio = Scalar(0.5);    // r
  Scalar reduction = Scalar(20);          // α
  Scalar rho_min = Scalar(20);            // ρ_min
};

template <typename Scalar>
constexpr auto fields(FieldsOf<SelfTuningParameters<Scalar>>) noexcept {
  using P = SelfTuningParameters<Scalar>;
  return std::tuple{
      field("r", &P::increase_ratio, "1", ranges::nonnegative, "Increase ratio r of the self-tuning rule."),
      field("alpha", &P::reduction, "rad/s²", ranges::nonnegative, "Reduction α of the self-tuning rule."),
      field("rho_min", &P::rho_min, "rad/s²", ranges::nonnegative, "Lower bound ρ_min of the self-tuned ρ."),
  };
}
static_assert(lists_every_member<SelfTuningParameters<double>>());

/// Eq. 31: the disturbance estimate D(k).
template <typename Scalar>
[[nodiscard]] constexpr Scalar disturbance_estimate(Scalar desired_acceleration, Scalar a_hat,
                                                    Scalar velocity) noexcept {
  return desired_acceleration + a_hat * velocity;
}

/// Eq. 32 with the lower bound of Table 1.
template <typename Scalar>
[[nodiscard]] inline Scalar self_tuned_rho(const SelfTuningParameters<Scalar>& p,
                                           Scalar disturbance) noexcept {
  const Scalar rho = (Scalar(1) + p.increase_ratio) * std::abs(disturbance) + p.reduction / Scalar(2);
  return rho >= p.rho_min ? rho : p.rho_min;  // NaN → ρ_min
}

}  // namespace dcservo
