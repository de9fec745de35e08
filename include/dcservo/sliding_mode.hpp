// dcservo/sliding_mode.hpp — sliding mode position control with live RLS
// estimates (paper Eqs. 16–32; docs/model.md §6): `smc-fixed` and `smc-adaptive`.
//
//   e₁ = θ_d − θ_m,  e₂ = ω_d − ω_m,  σ = e₂ + c·e₁  (c > 0)       (Eqs. 16, 17, 22)
//   v_cmd = (c·e₂ + ρ·sign(σ)) / B̂,  sign(0) = 0                    (Eq. 30)
//   fixed ρ:     ρ = rho
//   adaptive ρ:  ρ = self_tuned_rho(D), D = ω̇_d + Â ω_m            (Table 1, Eqs. 31–32)
//                (+ ρ_R with reaching = "aware": self_tuning.hpp, docs/model.md §6)
//                (+ d̂ with method = "robust" and load_in_self_tuning: an extension,
//                 docs/robust-estimation.md; 0 for the paper method)
//   load_feedforward (robust, off by default; an extension of Eq. 30):
//                v_cmd = (c·e₂ + d̂ + ρ·sign(σ)) / B̂, and D leaves d̂ out
// B̂ is the estimator's B̂ projected to [b_min, b_max]. At each sample the
// estimator is first updated with ω_m(k−1), v(k−1), ω_m(k) (docs/model.md §4,
// step 2), then the law uses the new θ̂(k).
// Inputs: ControlInput (control_input.hpp). Output: v_cmd [V] (the caller
// clamps it; see voltage_limiter.hpp). Preconditions: c > 0, rho ≥ 0.
// The estimator is a template parameter (estimator.hpp): Estimator<Scalar>,
// the default, is the method read from `method` at run time (dispatched once
// per sample); PaperEstimator<Scalar> or RobustMethodEstimator<Scalar> fix it
// at compile time (PaperSlidingModeController: no robust code in the build;
// then parameters.estimator.method must name that method). Same arithmetic,
// bit for bit, either way.
#pragma once

#include <array>
#include <cassert>
#include <cmath>

#include "dcservo/control_input.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/self_tuning.hpp"

namespace dcservo {

enum class SwitchingGainMode { fixed, adaptive };
constexpr std::array<EnumText<SwitchingGainMode>, 2> enum_table(EnumTag<SwitchingGainMode>) noexcept {
  return {{{"fixed", SwitchingGainMode::fixed}, {"adaptive", SwitchingGainMode::adaptive}}};
}

template <typename Scalar>
struct SlidingModeParameters {
  SwitchingGainMode mode = SwitchingGainMode::adaptive;
  Scalar c = Scalar(20);
  Scalar rho = Scalar(200);  // fixed mode
  SelfTuningParameters<Scalar> self_tuning{};  // adaptive mode
  EstimatorParameters<Scalar> estimator{};
};

template <typename Scalar>
constexpr auto fields(FieldsOf<SlidingModeParameters<Scalar>>) noexcept {
  using P = SlidingModeParameters<Scalar>;
  return std::tuple{
      internal(&P::mode, "fixed or adaptive ρ, from the controller type."),
      field("c", &P::c, "1/s", ranges::positive, "Sliding surface slope c (σ = e₂ + c e₁)."),
      field("rho", &P::rho, "rad/s²", ranges::nonnegative, "Fixed switching gain ρ.", "smc-fixed"),
      field("", &P::self_tuning, "", ranges::real, "Self-tuning rule of ρ.", "smc-adaptive"),
      field("estimator", &P::estimator, "", ranges::real, "The estimator, sub-table [controller.estimator]."),
  };
}
static_assert(lists_every_member<SlidingModeParameters<double>>());

template <typename Scalar>
[[nodiscard]] constexpr Scalar sign_of(Scalar x) noexcept {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

template <typename Scalar, typename EstimatorType = Estimator<Scalar>>
class SlidingModeController {
 public:
  using EstimatorT = EstimatorType;

  SlidingModeController() = default;
  explicit SlidingModeController(const SlidingModeParameters<Scalar>& p) noexcept
      : parameters_(p), estimator_(p.estimator) {
    assert(check(p).ok());
  }

  void reset() noexcept {
    estimator_.reset();
    reaching_.reset();
    signals_ = {};
  }

  [[nodiscard]] DCSERVO_ALWAYS_INLINE Scalar update(const ControlInput<Scalar>& in) noexcept {
    if constexpr (is_estimator_one_of_v<EstimatorType>)
      return estimator_.visit([&](auto& e) DCSERVO_ALWAYS_INLINE_LAMBDA { return step(e, in); });
    else
      return step(estimator_, in);
  }

  [[nodiscard]] const ControllerSignals<Scalar>& signals() const noexcept { return signals_; }
  [[nodiscard]] const EstimatorType& estimator() const noexcept { return estimator_; }
  [[nodiscard]] const SlidingModeParameters<Scalar>& parameters() const noexcept { return parameters_; }

 private:
  /// One sample with the method E (the held one, for the one-of).
  template <typename E>
  [[nodiscard]] DCSERVO_ALWAYS_INLINE Scalar step(E& estimator, const ControlInput<Scalar>& in) noexcept {
    estimator.update(in.measurement, in.previous_voltage_v, in.sample_time_s);
    const auto& p = parameters_;
    const auto theta_hat = estimator.estimate();
    const Scalar b_hat = estimator.b_for_control();
    const Scalar e1 = in.reference.angle_rad - in.measurement.angle_rad;
    const Scalar e2 = in.reference.velocity_rad_per_s - in.measurement.velocity_rad_per_s;
    const Scalar sigma = e2 + p.c * e1;
    const Scalar rho =
        p.mode == SwitchingGainMode::fixed
            ? p.rho
            : self_tuned_rho(p.self_tuning,
                             disturbance_estimate(in.reference.acceleration_rad_per_s2,
                                                  theta_hat.a_hat_per_s, in.measurement.velocity_rad_per_s) +
                                 estimator.self_tuning_load()) +
                  (p.mode == SwitchingGainMode::adaptive && p.self_tuning.reaching == ReachingMode::aware
                       ? reaching_.update(in.reference.segment, sigma, in.sample_time_s, p.self_tuning.reaching_time_s)
                       : Scalar(0));
    signals_.e1_rad = e1;
    signals_.e2_rad_per_s = e2;
    signals_.sigma = sigma;
    signals_.rho = rho;
    signals_.a_hat_per_s = theta_hat.a_hat_per_s;
    signals_.b_hat = theta_hat.b_hat;
    signals_.d_hat_rad_per_s2 =
        E::kEstimatesLoad ? estimator.load_estimate() : ControllerSignals<Scalar>::kUndefined;
    return (p.c * e2 + estimator.load_feedforward() + rho * sign_of(sigma)) / b_hat;
  }

  SlidingModeParameters<Scalar> parameters_{};
  EstimatorType estimator_{};
  ReachingTerm<Scalar> reaching_{};
  ControllerSignals<Scalar> signals_{};
};

/// The sliding mode controller with the paper's RLS fixed at compile time:
/// the robust estimator is neither a member nor instantiated.
template <typename Scalar>
using PaperSlidingModeController = SlidingModeController<Scalar, PaperEstimator<Scalar>>;

}  // namespace dcservo
