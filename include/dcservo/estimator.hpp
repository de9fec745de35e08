// dcservo/estimator.hpp — the estimator a sliding mode controller owns,
// selected by `method` in [controller.estimator].
//
// `paper`:  RlsMultiForgetting (Eqs. 5–15) on the measured velocity, as published.
// `robust`: RobustEstimator (robust_estimator.hpp): state-variable-filter
//           regressors from the measured angle, a load term d, directional
//           forgetting, bounded information, outlier clipping, projection.
// Inputs per sample: measurement θ_m(k), ω_m(k), v(k−1) applied, Ts.
// Output: θ̂ = [Â, B̂] and B̂ projected to [b_min, b_max] for the control law;
// for `robust` also d̂, which the self-tuning rule adds to D(k) when
// load_in_self_tuning is set (an extension of Eq. 31, docs/robust-estimation.md),
// or which the law adds as equivalent control when load_feedforward is set
// (an extension of Eq. 30, off by default).
// Guard (both methods): a sample whose θ_m and ω_m are bit-identical to the
// previous one while ω_m ≠ 0 is a held or stuck measurement (no sensor model
// produces it) and is not used for an update.
// Preconditions: those of the selected method; 0 < b_min ≤ b_max (BBounds,
// parameter_estimate.hpp: the one pair both methods' projections use).
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "dcservo/inline.hpp"
#include "dcservo/measurement.hpp"
#include "dcservo/parameter_estimate.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/robust_estimator_fields.hpp"

namespace dcservo {

enum class EstimatorMethod { paper, robust };
constexpr std::array<EnumText<EstimatorMethod>, 2> enum_table(EnumTag<EstimatorMethod>) noexcept {
  return {{{"paper", EstimatorMethod::paper}, {"robust", EstimatorMethod::robust}}};
}

template <typename Scalar>
struct EstimatorParameters {
  EstimatorMethod method = EstimatorMethod::paper;
  RlsParameters<Scalar> rls{};
  RobustEstimatorParameters<Scalar> robust{};
  /// B̂'s bounds: the law's projection (both methods) and the robust estimator's own.
  BBounds<Scalar> b_bounds{};
  /// robust only: D(k) = ω̇_d + Â ω_m + d̂ in the self-tuning rule (extension).
  bool load_in_self_tuning = true;
  /// robust only: d̂ as equivalent control in the law, v = (c e₂ + d̂ + ρ sgn σ)/B̂
  /// (an extension of Eq. 30, off by default); D(k) then leaves d̂ out.
  bool load_feedforward = false;
};

template <typename Scalar>
constexpr auto fields(FieldsOf<EstimatorParameters<Scalar>>) noexcept {
  using P = EstimatorParameters<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("method", &P::method, "", r::real,
            "Estimator: `paper` is Eqs. 5–15 as published; `robust` is docs/robust-estimation.md."),
      field("", &P::rls, "", r::real, "The paper's RLS.", "method=paper"),
      field("", &P::robust, "", r::real, "The robust estimator.", "method=robust"),
      field("", &P::b_bounds, "", r::real, "B̂'s bounds b_min, b_max (parameter_estimate.hpp)."),
      field("load_in_self_tuning", &P::load_in_self_tuning, "", r::real,
            "The self-tuning rule uses D = ω̇_d + Â ω_m + d̂ (extension of Eq. 31).", "method=robust|smc-adaptive"),
      field("load_feedforward", &P::load_feedforward, "", r::real,
            "d̂ as equivalent control, v = (c e₂ + d̂ + ρ sgn σ)/B̂ (extension of Eq. 30); D then leaves d̂ out.",
            "method=robust"),
  };
}
static_assert(lists_every_member<EstimatorParameters<double>>());


template <typename Scalar>
class Estimator {
 public:
  Estimator() = default;
  explicit Estimator(const EstimatorParameters<Scalar>& p) noexcept
      : parameters_(p), rls_(p.rls), robust_(p.robust, p.b_bounds) {
    assert(check(p).ok());
    reset();
  }

  void reset() noexcept {
    rls_.reset();
    robust_.reset();
    has_previous_ = false;
    held_samples_ = 0;
    sync_covariance();
  }
  void update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar sample_time_s) noexcept {
    const bool held = has_previous_ && m.angle_rad == previous_.angle_rad &&
                      m.velocity_rad_per_s == previous_.velocity_rad_per_s && m.velocity_rad_per_s != Scalar(0);
    previous_ = m;
    has_previous_ = true;
    if (held) ++held_samples_;
    if (parameters_.method == EstimatorMethod::paper) [[likely]] {
      if (!held) (void)rls_.update(m.velocity_rad_per_s, previous_voltage_v, sample_time_s);
    } else {
      update_robust(m, previous_voltage_v, sample_time_s);
    }
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept {
    return parameters_.method == EstimatorMethod::paper ? rls_.estimate() : robust_.estimate();
  }
  [[nodiscard]] Scalar b_for_control() const noexcept {
    return project_b(estimate().b_hat, parameters_.b_bounds);
  }
  /// d̂ [rad/s²] (robust; 0 for paper).
  [[nodiscard]] Scalar load_estimate() const noexcept {
    return parameters_.method == EstimatorMethod::robust ? robust_.load_estimate() : Scalar(0);
  }
  /// The term the self-tuning rule adds to D(k): d̂ if enabled for robust (and
  /// not already compensated by load_feedforward), else 0.
  [[nodiscard]] Scalar self_tuning_load() const noexcept {
    if (parameters_.method != EstimatorMethod::robust || !parameters_.load_in_self_tuning) return Scalar(0);
    if (parameters_.load_feedforward) return std::abs(robust_.load_change_estimate());
    return robust_.load_estimate();
  }
  /// The equivalent-control term the law adds to c·e₂: d̂ with load_feedforward (robust), else 0.
  [[nodiscard]] Scalar load_feedforward() const noexcept {
    if (parameters_.method != EstimatorMethod::robust || !parameters_.load_feedforward) return Scalar(0);
    return robust_.load_estimate();
  }
  /// P of Â and B̂ (paper: P₁, P₂; robust: the diagonal of R⁻¹).
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept {
    return parameters_.method == EstimatorMethod::paper ? rls_.covariance() : robust_covariance_;
  }
  [[nodiscard]] std::uint64_t held_samples() const noexcept { return held_samples_; }
  [[nodiscard]] const EstimatorParameters<Scalar>& parameters() const noexcept { return parameters_; }
  [[nodiscard]] const RlsMultiForgetting<Scalar>& rls() const noexcept { return rls_; }
  [[nodiscard]] const RobustEstimator<Scalar>& robust() const noexcept { return robust_; }

 private:
  /// Out of line, so that the paper method's sample keeps its registers.
  DCSERVO_NOINLINE void update_robust(const Measurement<Scalar>& m, Scalar previous_voltage_v,
                                      Scalar sample_time_s) noexcept {
    (void)robust_.update(m, previous_voltage_v, sample_time_s);  // has its own held-sample guard
    sync_covariance();
  }
  void sync_covariance() noexcept {
    const auto& d = robust_.covariance_diagonal();
    robust_covariance_ = {d[0], d[1]};
  }
  EstimatorParameters<Scalar> parameters_{};
  RlsMultiForgetting<Scalar> rls_{};
  RobustEstimator<Scalar> robust_{};
  std::array<Scalar, 2> robust_covariance_{};
  Measurement<Scalar> previous_{};
  std::uint64_t held_samples_ = 0;
  bool has_previous_ = false;
};

}  // namespace dcservo
