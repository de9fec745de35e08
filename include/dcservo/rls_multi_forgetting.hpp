// dcservo/rls_multi_forgetting.hpp — recursive least squares with one
// forgetting factor per parameter (paper Eqs. 5–15; docs/model.md §5), the
// estimator `method = "paper"`.
//
// Regressor and output (erratum to Eq. 6: φ₂ carries Ts so that θ̂₂ = B):
//   φ(k) = [−ω_m(k−1)·Ts, v(k−1)·Ts],   y(k) = ω_m(k) − ω_m(k−1)
// Per-parameter gain and covariance (Eqs. 12–13):
//   L_i = P_i φ_i / (λ_i + φ_i² P_i),   P_i ← (1 − L_i φ_i) P_i / λ_i
// Coupled solution (Eq. 14):
//   [1, L₁φ₂; L₂φ₁, 1] θ̂(k) = [θ̂₁(k−1) + L₁(y − φ₁θ̂₁(k−1));
//                               θ̂₂(k−1) + L₂(y − φ₂θ̂₂(k−1))]
// with determinant 1 − (L₁φ₁)(L₂φ₂) > 0 since each L_iφ_i ∈ [0, 1).
// Evaluated over the common denominators d_i = λ_i + φ_i² P_i (the same
// equations, multiplied out; docs/model.md §5):
//   D = λ₁λ₂ + λ₁ P₂φ₂² + λ₂ P₁φ₁² > 0,   determinant = D / (d₁ d₂)
//   e = y − φ₁ θ̂₁(k−1) − φ₂ θ̂₂(k−1)
//   θ̂₁(k) = θ̂₁(k−1) + (λ₂ P₁φ₁ / D)·e,   θ̂₂(k) = θ̂₂(k−1) + (λ₁ P₂φ₂ / D)·e
//   P_i ← P_i / d_i
// Neither 1 − L_iφ_i nor 1 − (L₁φ₂)(L₂φ₁) is formed, so nothing cancels when
// L_iφ_i nears 1; θ̂_i stays bit for bit where φ_i = 0; no division waits for
// another or for y, so y reaches θ̂ through three operations.
// Guards (docs/model.md §5, not in the paper): P_i ≤ covariance_max_i
// (no windup at rest); non-finite inputs, or a determinant below
// kMinDeterminant, skip the update and count a skipped sample.
// Inputs per sample: ω_m(k), v(k−1) (applied), Ts. The first sample only
// stores ω_m. Preconditions: 0 < λ_i ≤ 1, P_i(0) > 0, covariance_max_i ≥ P_i(0).
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "dcservo/parameter_estimate.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct RlsParameters {
  std::array<Scalar, 2> forgetting{Scalar(0.995), Scalar(0.995)};
  std::array<Scalar, 2> initial_estimate{Scalar(1), Scalar(100)};
  std::array<Scalar, 2> initial_covariance{Scalar(1e4), Scalar(1e8)};
  std::array<Scalar, 2> covariance_max{Scalar(1e4), Scalar(1e8)};
};

template <typename Scalar>
constexpr auto fields(FieldsOf<RlsParameters<Scalar>>) noexcept {
  using P = RlsParameters<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("forgetting", &P::forgetting, "1", r::unit_open_closed, "Forgetting factors λ₁, λ₂."),
      field("initial_estimate", &P::initial_estimate, "1/s, rad/(s²·V)", r::real, "θ̂(0) = [Â, B̂]."),
      field("initial_covariance", &P::initial_covariance, "", r::positive, "P(0) per parameter."),
      field("covariance_max", &P::covariance_max, "", r::positive, "Upper bound of P_i (no windup at rest)."),
  };
}
static_assert(lists_every_member<RlsParameters<double>>());

template <typename Scalar>
constexpr Violation relations(const RlsParameters<Scalar>& p) noexcept {
  for (int n = 0; n < 2; ++n)
    if (!(p.covariance_max[n] >= p.initial_covariance[n]))
      return {"covariance_max", double(p.covariance_max[n]), {double(p.initial_covariance[n]), ranges::kInf, false, true},
              "covariance_max must be ≥ initial_covariance", n};
  return {};
}

template <typename Scalar>
class RlsMultiForgetting {
 public:
  static constexpr Scalar kMinDeterminant = Scalar(1e-6);

  RlsMultiForgetting() { reset(); }
  explicit RlsMultiForgetting(const RlsParameters<Scalar>& p) noexcept
      : parameters_(p) {
    assert(check(p).ok());
    reset();
  }

  void reset() noexcept {
    theta_ = parameters_.initial_estimate;
    covariance_ = parameters_.initial_covariance;
    has_previous_ = false;
    previous_velocity_ = Scalar(0);
    skipped_ = 0;
    determinant_ = {Scalar(1), Scalar(1)};
  }

  /// One sample k: uses ω_m(k−1) (stored), v(k−1), ω_m(k). Returns false if skipped.
  bool update(Scalar velocity_rad_per_s, Scalar previous_voltage_v, Scalar sample_time_s) noexcept {
    if (!std::isfinite(velocity_rad_per_s)) {
      ++skipped_;
      return false;  // keep the last good ω_m as ω_m(k−1)
    }
    if (!has_previous_) {
      previous_velocity_ = velocity_rad_per_s;
      has_previous_ = true;
      return false;
    }
    const std::array<Scalar, 2> phi{-previous_velocity_ * sample_time_s,
                                    previous_voltage_v * sample_time_s};
    const Scalar y = velocity_rad_per_s - previous_velocity_;
    previous_velocity_ = velocity_rad_per_s;
    return update_regression(phi, y);
  }

  /// The Eq. 12–14 update for a given regressor and output.
  bool update_regression(const std::array<Scalar, 2>& phi, Scalar y) noexcept {
    if (!std::isfinite(phi[0]) || !std::isfinite(phi[1]) || !std::isfinite(y)) {
      ++skipped_;
      return false;
    }
    // Eqs. 12–14 over the common denominators d_i = λ_i + φ_i² P_i (see the top of this file).
    const Scalar p1 = covariance_[0], p2 = covariance_[1];
    const Scalar lambda1 = parameters_.forgetting[0], lambda2 = parameters_.forgetting[1];
    const Scalar p1_phi1 = p1 * phi[0], p2_phi2 = p2 * phi[1];
    const Scalar d1 = lambda1 + phi[0] * p1_phi1, d2 = lambda2 + phi[1] * p2_phi2;
    const Scalar denominator = lambda1 * lambda2 + lambda1 * (phi[1] * p2_phi2) + lambda2 * (phi[0] * p1_phi1);
    // determinant = (D/d₁)/d₂; D ≤ d₁d₂, so D/d₁ is finite where d₁d₂ would overflow.
    const Scalar denominator_over_d1 = denominator / d1;
    determinant_ = {denominator_over_d1, d2};
    // The gains need no ω_m(k); y enters last.
    const Scalar inverse_denominator = Scalar(1) / denominator;
    const Scalar gain1 = lambda2 * p1_phi1 * inverse_denominator;
    const Scalar gain2 = lambda1 * p2_phi2 * inverse_denominator;
    const Scalar error = y - (phi[0] * theta_[0] + phi[1] * theta_[1]);
    const Scalar t1 = theta_[0] + gain1 * error, t2 = theta_[1] + gain2 * error;
    if (!(denominator_over_d1 >= kMinDeterminant * d2) || !std::isfinite(denominator) || !std::isfinite(t1) ||
        !std::isfinite(t2)) {
      ++skipped_;
      return false;
    }
    const Scalar next1 = p1 / d1, next2 = p2 / d2;
    const Scalar max1 = parameters_.covariance_max[0], max2 = parameters_.covariance_max[1];
    theta_ = {t1, t2};
    covariance_ = {next1 < max1 ? next1 : max1, next2 < max2 ? next2 : max2};
    return true;
  }

  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept { return {theta_[0], theta_[1]}; }
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept { return covariance_; }
  [[nodiscard]] Scalar last_determinant() const noexcept { return determinant_[0] / determinant_[1]; }
  [[nodiscard]] std::uint32_t skipped_updates() const noexcept { return skipped_; }
  [[nodiscard]] const RlsParameters<Scalar>& parameters() const noexcept { return parameters_; }

 private:
  RlsParameters<Scalar> parameters_{};
  std::array<Scalar, 2> theta_{};
  std::array<Scalar, 2> covariance_{};
  Scalar previous_velocity_ = Scalar(0);
  std::array<Scalar, 2> determinant_{Scalar(1), Scalar(1)};  // D/d₁ and d₂ of the last update
  std::uint32_t skipped_ = 0;
  bool has_previous_ = false;
};

}  // namespace dcservo
