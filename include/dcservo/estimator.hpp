// dcservo/estimator.hpp — the estimator a sliding mode controller owns,
// selected by `method` in [controller.estimator].
//
// `paper`:  PaperEstimator: RlsMultiForgetting (Eqs. 5–15) on the measured
//           velocity, as published.
// `robust`: RobustMethodEstimator: RobustEstimator (robust_estimator.hpp):
//           state-variable-filter regressors from the measured angle, a load
//           term d, directional forgetting, bounded information, outlier
//           clipping, projection.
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
//
// Design (issue #23): each method is its own type with one interface
// (reset, update, estimate, b_for_control, load_estimate, self_tuning_load,
// load_feedforward, covariance, held_samples; kMethod, kEstimatesLoad), and
// Estimator is one of them, held by value in a std::variant and chosen at run
// time from `method` (the scenario, CLI and Python path). The owner of an
// estimator is templated on its type (SlidingModeController<Scalar, E>, with
// E = Estimator<Scalar> by default), so a build that names PaperEstimator
// instantiates no robust code (the Cortex-M4F firmware, examples/embedded);
// the one-of is dispatched once per sample (Estimator::visit), and every
// alternative's arithmetic is the same whether called directly or through it.
// All per-sample calls are noexcept and allocation-free.
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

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


/// The held-measurement guard both methods share: a sample bit-identical to
/// the previous one while ω_m ≠ 0 is held.
template <typename Scalar>
class HeldSampleGuard {
 public:
  void reset() noexcept {
    has_previous_ = false;
    held_samples_ = 0;
  }
  /// True (and counted) if m is held; m becomes the previous sample.
  bool held(const Measurement<Scalar>& m) noexcept {
    const bool same = has_previous_ && m.angle_rad == previous_.angle_rad &&
                      m.velocity_rad_per_s == previous_.velocity_rad_per_s && m.velocity_rad_per_s != Scalar(0);
    previous_ = m;
    has_previous_ = true;
    if (same) ++held_samples_;
    return same;
  }
  [[nodiscard]] std::uint64_t held_samples() const noexcept { return held_samples_; }

 private:
  Measurement<Scalar> previous_{};
  std::uint64_t held_samples_ = 0;
  bool has_previous_ = false;
};

/// `method = "paper"`: the RLS of Eqs. 5–15 behind the held-sample guard; no load term.
template <typename Scalar>
class PaperEstimator {
 public:
  static constexpr EstimatorMethod kMethod = EstimatorMethod::paper;
  static constexpr bool kEstimatesLoad = false;

  PaperEstimator() = default;
  /// Uses p.rls and p.b_bounds; precondition p.method == paper.
  explicit PaperEstimator(const EstimatorParameters<Scalar>& p) noexcept : rls_(p.rls), b_bounds_(p.b_bounds) {
    assert(p.method == kMethod && check(p.b_bounds).ok());
    reset();
  }

  void reset() noexcept {
    rls_.reset();
    guard_.reset();
  }
  void update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar sample_time_s) noexcept {
    if (!guard_.held(m)) (void)rls_.update(m.velocity_rad_per_s, previous_voltage_v, sample_time_s);
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept { return rls_.estimate(); }
  [[nodiscard]] Scalar b_for_control() const noexcept { return project_b(estimate().b_hat, b_bounds_); }
  /// No load term: d̂ = 0, and nothing added to D(k) or to the law.
  [[nodiscard]] Scalar load_estimate() const noexcept { return Scalar(0); }
  [[nodiscard]] Scalar self_tuning_load() const noexcept { return Scalar(0); }
  [[nodiscard]] Scalar load_feedforward() const noexcept { return Scalar(0); }
  /// P₁, P₂.
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept { return rls_.covariance(); }
  [[nodiscard]] std::uint64_t held_samples() const noexcept { return guard_.held_samples(); }
  [[nodiscard]] const RlsMultiForgetting<Scalar>& rls() const noexcept { return rls_; }
  [[nodiscard]] const BBounds<Scalar>& b_bounds() const noexcept { return b_bounds_; }

 private:
  RlsMultiForgetting<Scalar> rls_{};
  BBounds<Scalar> b_bounds_{};
  HeldSampleGuard<Scalar> guard_{};
};

/// `method = "robust"`: RobustEstimator (robust_estimator.hpp, with its own
/// held-sample guard; this one only counts), and how d̂ enters the law.
template <typename Scalar>
class RobustMethodEstimator {
 public:
  static constexpr EstimatorMethod kMethod = EstimatorMethod::robust;
  static constexpr bool kEstimatesLoad = true;

  RobustMethodEstimator() noexcept { reset(); }
  /// Uses p.robust, p.b_bounds and the two load flags; precondition p.method == robust.
  explicit RobustMethodEstimator(const EstimatorParameters<Scalar>& p) noexcept
      : robust_(p.robust, p.b_bounds),
        b_bounds_(p.b_bounds),
        load_in_self_tuning_(p.load_in_self_tuning),
        load_feedforward_(p.load_feedforward) {
    assert(p.method == kMethod);
    reset();
  }

  void reset() noexcept {
    robust_.reset();
    guard_.reset();
    sync_covariance();
  }
  /// Out of line, so that the paper method's sample in a one-of (Estimator) keeps its registers.
  DCSERVO_NOINLINE void update(const Measurement<Scalar>& m, Scalar previous_voltage_v,
                               Scalar sample_time_s) noexcept {
    (void)guard_.held(m);
    (void)robust_.update(m, previous_voltage_v, sample_time_s);  // has its own held-sample guard
    sync_covariance();
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept { return robust_.estimate(); }
  [[nodiscard]] Scalar b_for_control() const noexcept { return project_b(estimate().b_hat, b_bounds_); }
  /// d̂ [rad/s²].
  [[nodiscard]] Scalar load_estimate() const noexcept { return robust_.load_estimate(); }
  /// The term the self-tuning rule adds to D(k): d̂ if load_in_self_tuning
  /// (|d̂ − d̄_g| if load_feedforward already compensates d̂), else 0.
  [[nodiscard]] Scalar self_tuning_load() const noexcept {
    if (!load_in_self_tuning_) return Scalar(0);
    if (load_feedforward_) return std::abs(robust_.load_change_estimate());
    return robust_.load_estimate();
  }
  /// The equivalent-control term the law adds to c·e₂: d̂ with load_feedforward, else 0.
  [[nodiscard]] Scalar load_feedforward() const noexcept {
    return load_feedforward_ ? robust_.load_estimate() : Scalar(0);
  }
  /// The diagonal of R⁻¹ for Â and B̂.
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept { return covariance_; }
  [[nodiscard]] std::uint64_t held_samples() const noexcept { return guard_.held_samples(); }
  [[nodiscard]] const RobustEstimator<Scalar>& robust() const noexcept { return robust_; }
  [[nodiscard]] const BBounds<Scalar>& b_bounds() const noexcept { return b_bounds_; }

 private:
  void sync_covariance() noexcept {
    const auto& d = robust_.covariance_diagonal();
    covariance_ = {d[0], d[1]};
  }
  RobustEstimator<Scalar> robust_{};
  BBounds<Scalar> b_bounds_{};
  std::array<Scalar, 2> covariance_{};
  HeldSampleGuard<Scalar> guard_{};
  bool load_in_self_tuning_ = true;
  bool load_feedforward_ = false;
};

/// One of the methods, chosen at run time by `method` and held by value
/// (std::variant, no heap). Each accessor forwards to the held method;
/// visit(f) calls f(held method) once, so a caller that steps through it
/// dispatches once per sample and then runs the method's own code.
template <typename Scalar>
class Estimator {
 public:
  using Alternatives = std::variant<PaperEstimator<Scalar>, RobustMethodEstimator<Scalar>>;

  Estimator() = default;  // the paper method with default parameters
  explicit Estimator(const EstimatorParameters<Scalar>& p) noexcept : held_(make(p)) { assert(check(p).ok()); }

  /// f(held method), for f callable with each alternative (same return type).
  template <typename F>
  DCSERVO_ALWAYS_INLINE decltype(auto) visit(F&& f) noexcept {
    if (auto* robust = std::get_if<RobustMethodEstimator<Scalar>>(&held_)) [[unlikely]]
      return std::forward<F>(f)(*robust);
    return std::forward<F>(f)(*std::get_if<PaperEstimator<Scalar>>(&held_));
  }
  template <typename F>
  DCSERVO_ALWAYS_INLINE decltype(auto) visit(F&& f) const noexcept {
    if (const auto* robust = std::get_if<RobustMethodEstimator<Scalar>>(&held_)) [[unlikely]]
      return std::forward<F>(f)(*robust);
    return std::forward<F>(f)(*std::get_if<PaperEstimator<Scalar>>(&held_));
  }

  void reset() noexcept {
    visit([](auto& e) { e.reset(); });
  }
  void update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar sample_time_s) noexcept {
    visit([&](auto& e) { e.update(m, previous_voltage_v, sample_time_s); });
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept {
    return visit([](const auto& e) { return e.estimate(); });
  }
  [[nodiscard]] Scalar b_for_control() const noexcept {
    return visit([](const auto& e) { return e.b_for_control(); });
  }
  /// d̂ [rad/s²] (robust; 0 for paper).
  [[nodiscard]] Scalar load_estimate() const noexcept {
    return visit([](const auto& e) { return e.load_estimate(); });
  }
  /// The term the self-tuning rule adds to D(k) (robust with load_in_self_tuning; else 0).
  [[nodiscard]] Scalar self_tuning_load() const noexcept {
    return visit([](const auto& e) { return e.self_tuning_load(); });
  }
  /// The equivalent-control term the law adds to c·e₂ (robust with load_feedforward; else 0).
  [[nodiscard]] Scalar load_feedforward() const noexcept {
    return visit([](const auto& e) { return e.load_feedforward(); });
  }
  /// P of Â and B̂ (paper: P₁, P₂; robust: the diagonal of R⁻¹).
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept {
    return visit([](const auto& e) -> const std::array<Scalar, 2>& { return e.covariance(); });
  }
  [[nodiscard]] std::uint64_t held_samples() const noexcept {
    return visit([](const auto& e) { return e.held_samples(); });
  }
  [[nodiscard]] EstimatorMethod method() const noexcept {
    return visit([](const auto& e) { return e.kMethod; });
  }
  /// The paper method's RLS, or nullptr if the robust method is held.
  [[nodiscard]] const RlsMultiForgetting<Scalar>* rls() const noexcept {
    const auto* e = std::get_if<PaperEstimator<Scalar>>(&held_);
    return e ? &e->rls() : nullptr;
  }
  /// The robust estimator, or nullptr if the paper method is held.
  [[nodiscard]] const RobustEstimator<Scalar>* robust() const noexcept {
    const auto* e = std::get_if<RobustMethodEstimator<Scalar>>(&held_);
    return e ? &e->robust() : nullptr;
  }
  [[nodiscard]] const Alternatives& variant() const noexcept { return held_; }

 private:
  static Alternatives make(const EstimatorParameters<Scalar>& p) noexcept {
    if (p.method == EstimatorMethod::robust) return Alternatives(std::in_place_type<RobustMethodEstimator<Scalar>>, p);
    return Alternatives(std::in_place_type<PaperEstimator<Scalar>>, p);
  }
  Alternatives held_{};
};

/// True for a one-of estimator (a type with visit over its alternatives).
template <typename E>
inline constexpr bool is_estimator_one_of_v = false;
template <typename Scalar>
inline constexpr bool is_estimator_one_of_v<Estimator<Scalar>> = true;

}  // namespace dcservo
