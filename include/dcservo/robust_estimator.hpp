// dcservo/robust_estimator.hpp — the estimator `method = "robust"`: least
// squares on state-variable-filter regressors built from the measured angle,
// with a load term decoupled from (A, B) (docs/robust-estimation.md).
//
// Model (first order, L neglected, Eq. 3 plus a constant load):
//   ω̇ = −A ω + B v − d,   d = (τ_load + τ_c sgn ω)/J  [rad/s²]
// and, F being linear and time invariant, for the filtered signals
//   y = ω̇_f − ω₀ċ_f = φᵀθ,   φ = [−ω_f, v_f, −c_f],   θ = [A, B, d].
// One sample k composes the parts in include/dcservo/robust/:
//  1. measurement_screen.hpp: unusable and held samples restart the filters at
//     the next usable one; a glitch runs the filters on the prediction and
//     settles; a glitch run restarts them.
//  2. state_variable_filter.hpp: the λ_f bank (and the λ_d bank of the load,
//     load_filter_bandwidth_rad_per_s > 0) advance over the period.
//  3. the phase (RobustPhase): no update while the filters settle
//     (settle_time_constants/λ_f after a fault restart or a glitch) or, after a
//     change restart, until c_f ≥ restart_settle_level.
//  4. λ_h = load_highpass_rad_per_s > 0 (default): load_high_pass.hpp removes a
//     constant d·c_f, (A, B) are fitted on the high-passed y_h, φ_h (φ₃ = 0) and
//     load_observer.hpp gives d̂ from the unfiltered relation; load_step_guard.hpp
//     (load_step_threshold > 0) holds (A, B) while d̂ moves. λ_h = 0: θ = [A, B, d]
//     in one regression.
//  5. no update while |v_f| < v_gate and |ω_f| < ω_gate (the data carry no
//     excitation); else outlier_clip.hpp clips ε, change_detector.hpp watches
//     the clipped errors, least_squares.hpp updates θ̂ and R.
//  6. a detected change: R = R₀ (θ̂ kept); with restart_filters_on_change and
//     λ_h > 0, unless it looks like a load step, the λ_f bank and the high-pass
//     start again at (θ_m, ω_m) of that sample, R forgets only the scale of θ̂,
//     the error scale starts again and the guard pauses.
// Inputs per sample: θ_m(k) [rad], ω_m(k) [rad/s], v(k−1) applied [V], Ts [s].
// Outputs: Â [1/s], B̂ [rad/s²/V], d̂ [rad/s²], diag R⁻¹, counters. noexcept,
// no allocation. Every tunable is in seconds, rad/s or a pure number; the
// sample counts follow from the Ts passed in.
// Preconditions: λ_f > 0, λ_f·Ts ≤ 1, λ_d·Ts ≤ 1, 0 < λ ≤ 1, P₀ > 0,
// a_min ≤ a_max, 0 < b_min ≤ b_max (the BBounds passed in), load_max_rad_per_s2 ≥ 0, tr_max > 0,
// change_memory_s ≥ Ts, change_holdoff_s ≥ 0, max_glitch_run_s ≥ 0, settle_time_constants ≥ 0,
// 0 < restart_settle_level < 1 (c_f rises towards 1 and must reach it).
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "dcservo/measurement.hpp"
#include "dcservo/parameter_estimate.hpp"
#include "dcservo/robust/change_detector.hpp"
#include "dcservo/robust/least_squares.hpp"
#include "dcservo/robust/load_high_pass.hpp"
#include "dcservo/robust/load_observer.hpp"
#include "dcservo/robust/load_step_guard.hpp"
#include "dcservo/robust/measurement_screen.hpp"
#include "dcservo/robust/outlier_clip.hpp"
#include "dcservo/robust/sample_time.hpp"
#include "dcservo/robust/state_variable_filter.hpp"

namespace dcservo {

template <typename Scalar>
struct RobustEstimatorParameters {
  Scalar filter_bandwidth_rad_per_s = Scalar(10);   // λ_f
  Scalar directional_forgetting = Scalar(0.995);    // λ
  std::array<Scalar, 3> initial_estimate{Scalar(1), Scalar(100), Scalar(0)};      // Â, B̂, d̂
  std::array<Scalar, 3> prior_covariance{Scalar(100), Scalar(1e4), Scalar(1e4)};  // P₀ (diagonal prior)
  Scalar information_trace_max = Scalar(1e9);       // tr_max
  Scalar a_min = Scalar(0), a_max = Scalar(1e4);
  Scalar load_max_rad_per_s2 = Scalar(1e5);         // |d̂| ≤ this
  Scalar voltage_gate_v = Scalar(0.002);            // v_gate
  Scalar velocity_gate_rad_per_s = Scalar(0.05);    // ω_gate
  Scalar outlier_threshold = Scalar(4);             // κ
  Scalar glitch_threshold_rad = Scalar(0.05);
  /// A run of glitches longer than this [s] is a real jump: the filters restart.
  Scalar max_glitch_run_s = Scalar(0.003);
  /// After a fault restart or a glitch, no update for this many 1/λ_f.
  Scalar settle_time_constants = Scalar(6);
  /// The running mean of ε̃²/s² above which a change is detected.
  Scalar change_threshold = Scalar(6);
  /// Time constant [s] of that running mean.
  Scalar change_memory_s = Scalar(0.05);
  /// No second detection within this time [s] of samples the detector sees
  /// (updates, and guarded samples when restart_filters_on_change is on); also
  /// the guard's pause (in excited samples) after the start or a change
  /// restart, and the quiet time that ends a load-step episode.
  Scalar change_holdoff_s = Scalar(0.3);
  /// On a detected change, start the λ_f filters again from the current sample
  /// (with ω₀ for their free response), so the regression sees the new plant only.
  bool restart_filters_on_change = false;
  /// ... and skip the regression until c_f has risen to this level (the
  /// regressors are tiny before, and the prior alone would be fitted to them).
  Scalar restart_settle_level = Scalar(0.5);
  /// A change with |d̂ − d̄| > load_step_ratio·(|Â ω_f| + |B̂ v_f|) (d̂ from the
  /// λ_f filters) is taken for a load step: the information is reset (not
  /// inside the guard), the filters are not restarted.
  Scalar load_step_ratio = Scalar(0.1);
  /// λ_h of the high-pass s/(s+λ_h) that removes constant loads from the
  /// (A, B) regression; 0 puts d into the regression as a third parameter.
  Scalar load_highpass_rad_per_s = Scalar(2);
  /// Load-step guard κ_d (λ_h > 0): no (A, B) update while |d̂ − d̄| exceeds κ_d
  /// running RMS of itself (d̄: d̂ low-passed at λ_h), i.e. while the load
  /// moves; 0 (the default) disables the guard.
  Scalar load_step_threshold = Scalar(0);
  /// λ_d of the second state-variable filter λ_d²/(s+λ_d)² that d̂ is computed
  /// from (faster than λ_f, so d̂ follows a load step within ~2/λ_d); 0 (the
  /// default) uses λ_f.
  Scalar load_filter_bandwidth_rad_per_s = Scalar(0);
};

/// Counters of what the robust estimator did with its samples.
struct RobustEstimatorCounters {
  std::uint64_t updates = 0, unexcited = 0, settling = 0, rejected = 0, clipped = 0, filter_restarts = 0,
                information_resets = 0, load_guarded = 0, change_restarts = 0,
                load_steps = 0;  // detections the restart's classifier took for a load step
};

/// What the robust estimator does with the next sample.
enum class RobustPhase {
  idle,      // not started: the next usable sample starts the filters
  faulted,   // an unusable or held sample: the next usable one restarts them
  settling,  // the filters settle after a fault restart or a glitch
  rising,    // after a change restart, until c_f ≥ restart_settle_level
  running,   // every usable sample may update
};

template <typename Scalar>
class RobustEstimator {
 public:
  using Vector = std::array<Scalar, 3>;
  using Matrix = std::array<std::array<Scalar, 3>, 3>;

  RobustEstimator() noexcept { reset(); }
  explicit RobustEstimator(const RobustEstimatorParameters<Scalar>& p, const BBounds<Scalar>& b = {}) noexcept
      : p_(p), b_(b) {  // B̂ is projected to b: the estimator's b_min, b_max
    assert(check(p).ok() && check(b).ok());
    reset();
  }

  void reset() noexcept {
    core_.reset();
    observer_.reset(core_.estimate()[2]);
    high_pass_.restart();
    clip_.restart();
    detector_.reset();
    guard_.reset();
    phase_ = RobustPhase::idle;
    resume_ = RobustPhase::running;
    settle_left_ = 0;
    counters_ = {};
  }

  /// One sample k. Returns true if θ̂ was updated.
  bool update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar ts) noexcept {
    const Scalar angle = m.angle_rad, velocity = m.velocity_rad_per_s;
    if (!robust::MeasurementScreen<Scalar>::usable(m, previous_voltage_v, ts)) return fault();
    if (phase_ == RobustPhase::idle || phase_ == RobustPhase::faulted) {
      if (phase_ == RobustPhase::faulted) ++counters_.filter_restarts;
      restart(angle, velocity, ts);
      return false;
    }
    const Timing timing = timing_for(ts);
    switch (screen_.check(angle, velocity, timing.max_glitch_run)) {
      case robust::SampleVerdict::held: return fault();
      case robust::SampleVerdict::glitch_run:
        ++counters_.filter_restarts;
        restart(angle, velocity, ts);
        return false;
      case robust::SampleVerdict::glitch:
        ++counters_.rejected;
        advance(previous_voltage_v, screen_.prediction(), ts);  // the filters run on the prediction
        screen_.accept_prediction();
        enter(RobustPhase::settling, ts);
        return false;
      case robust::SampleVerdict::good: break;
    }
    advance(previous_voltage_v, angle, ts);
    screen_.accept(angle, velocity);
    if (phase_ == RobustPhase::settling) {
      ++counters_.settling;
      if (--settle_left_ <= 0) enter(resume_, ts);
      return false;
    }
    if (phase_ == RobustPhase::rising) {  // regressors still rising after a change restart
      if (bank_.constant() < p_.restart_settle_level) {
        ++counters_.settling;
        return false;
      }
      enter(RobustPhase::running, ts);
    }
    const Scalar y = bank_.acceleration(angle);
    const Vector phi{-bank_.velocity(), bank_.voltage(), -bank_.constant()};
    if (decoupled()) return decoupled_update(y, phi, angle, velocity, ts, timing);
    if (std::abs(phi[1]) < p_.voltage_gate_v && std::abs(phi[0]) < p_.velocity_gate_rad_per_s) {
      ++counters_.unexcited;
      return false;
    }
    const bool updated = regress(phi, y, timing).updated;
    observer_.set(core_.estimate()[2]);
    return updated;
  }

  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept {
    return {core_.estimate()[0], core_.estimate()[1]};
  }
  /// d̂ [rad/s²]: load (and Coulomb) torque over J.
  [[nodiscard]] Scalar load_estimate() const noexcept { return observer_.load(); }
  /// d̂ − d̄_g [rad/s²]: how far d̂ is from the guard's low-pass (a load still changing).
  [[nodiscard]] Scalar load_change_estimate() const noexcept { return observer_.load() - guard_.level(); }
  /// Â, B̂, d̂.
  [[nodiscard]] Vector parameters_estimate() const noexcept {
    return {core_.estimate()[0], core_.estimate()[1], observer_.load()};
  }
  /// Diagonal of P = R⁻¹ (Â, B̂, d̂).
  [[nodiscard]] const Vector& covariance_diagonal() const noexcept { return core_.covariance_diagonal(); }
  [[nodiscard]] const Matrix& information() const noexcept { return core_.information(); }
  [[nodiscard]] const RobustEstimatorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const RobustEstimatorParameters<Scalar>& parameters() const noexcept { return p_; }
  [[nodiscard]] const BBounds<Scalar>& b_bounds() const noexcept { return b_; }  // B̂'s projection
  [[nodiscard]] RobustPhase phase() const noexcept { return phase_; }

 private:
  /// The tunables in seconds as this Ts needs them.
  struct Timing {
    int holdoff, max_glitch_run, snapshot;
    Scalar detector_weight, scale_weight;
  };
  struct Regression {
    bool updated, change;
  };
  Timing timing_for(Scalar ts) const noexcept {
    using robust::memory_weight;
    using robust::samples_in;
    return {samples_in(p_.change_holdoff_s, ts), samples_in(p_.max_glitch_run_s, ts),
            samples_in(robust::LoadObserver<Scalar>::kSnapshotPeriodS, ts), memory_weight(p_.change_memory_s, ts),
            memory_weight(robust::OutlierClip<Scalar>::kScaleTimeConstantS, ts)};
  }
  bool decoupled() const noexcept { return p_.load_highpass_rad_per_s > Scalar(0); }
  bool guarded() const noexcept { return p_.load_step_threshold > Scalar(0); }
  bool has_load_filter() const noexcept { return p_.load_filter_bandwidth_rad_per_s > Scalar(0); }

  /// Every change of phase (RobustPhase) goes through here.
  void enter(RobustPhase next, Scalar ts) noexcept {
    switch (next) {
      case RobustPhase::idle: return;  // only reset() starts over
      case RobustPhase::faulted:
        if (phase_ == RobustPhase::idle) return;  // nothing to restart yet
        break;
      case RobustPhase::settling: {
        const Scalar n = p_.settle_time_constants / (p_.filter_bandwidth_rad_per_s * ts);
        settle_left_ = n > Scalar(1e6) ? 1000000 : int(n) + 1;
        if (settle_left_ <= 0) next = resume_;
        break;
      }
      case RobustPhase::rising:  // survives a fault restart and a glitch's settling
        resume_ = RobustPhase::rising;
        break;
      case RobustPhase::running:
        resume_ = RobustPhase::running;
        break;
    }
    phase_ = next;
  }
  /// An unusable or held sample: the filters restart at the next usable one.
  bool fault() noexcept {
    ++counters_.rejected;
    enter(RobustPhase::faulted, Scalar(1));
    return false;
  }
  /// Every filter at rest at θ (steady state of F); after a fault they settle.
  void restart(Scalar angle, Scalar velocity, Scalar ts) noexcept {
    const bool settle = phase_ != RobustPhase::idle;
    restart_regression(angle, velocity);
    load_bank_.restart(angle, velocity);
    guard_.restart();
    screen_.restart(angle, velocity);
    if (settle) {
      enter(RobustPhase::settling, ts);
    } else {
      enter(RobustPhase::running, ts);
    }
  }
  /// The λ_f bank and the high-pass behind it start again at (θ₀, ω₀).
  void restart_regression(Scalar angle, Scalar velocity) noexcept {
    bank_.restart(angle, velocity);
    high_pass_.restart();
    observer_.mark_restart();
  }
  /// One period of the filter banks, θ from the last angle to `angle`.
  void advance(Scalar voltage, Scalar angle, Scalar ts) noexcept {
    bank_.advance(voltage, screen_.last_angle(), angle, ts);
    if (has_load_filter()) load_bank_.advance(voltage, screen_.last_angle(), angle, ts);
  }
  bool decoupled_update(Scalar y, const Vector& phi, Scalar angle, Scalar velocity, Scalar ts,
                        const Timing& timing) noexcept {
    const Scalar alpha = robust::LoadHighPass<Scalar>::weight(p_.load_highpass_rad_per_s, ts);
    const auto h = high_pass_.advance(alpha, y, phi[0], phi[1], bank_.constant());
    // c_f is constant only once the filters have settled; until then the load leaves
    // −d·c_h in y_h, taken out with d̄_t as it was before the filters (re)started.
    const Scalar y_h = h.y + observer_.load_at_restart() * h.constant;
    observer_.track(alpha, timing.snapshot);
    if (guarded()) observe_load();  // the guard needs d̂ before it decides
    const bool excited =
        !(std::abs(h.phi[1]) < p_.voltage_gate_v && std::abs(h.phi[0]) < p_.velocity_gate_rad_per_s);
    bool updated = false, change = false;
    if (guarded() && guard_.holds(observer_.load(), alpha, excited, ts, timing.holdoff)) {
      ++counters_.load_guarded;
      change = guarded_detection(y_h, h.phi, timing);
      guard_.held();
    } else {
      if (guarded()) guard_.quiet(timing.holdoff);
      if (!excited) {
        ++counters_.unexcited;
      } else {
        const Regression r = regress(h.phi, y_h, timing);
        updated = r.updated;
        change = r.change;
      }
    }
    if (updated || !guarded()) observe_load();  // d̂ with the current Â, B̂
    if (change) {
      restart_regression(angle, velocity);
      ++counters_.change_restarts;
      enter(RobustPhase::rising, ts);
      guard_.pause();
    }
    return updated;
  }
  /// (A, B) are held, but a change of (A, B) must still be seen: d̂, computed with the
  /// old Â, B̂, then moves with the motion and would hold them for good. After one
  /// detection taken for a load step, no other until the guard has been quiet.
  bool guarded_detection(Scalar y_h, const Vector& phi_h, const Timing& timing) noexcept {
    Scalar error = y_h - core_.predict(phi_h);
    if (!p_.restart_filters_on_change || guard_.in_episode() || !std::isfinite(error)) return false;
    if (!screen_error(error, false, timing)) return false;
    if (is_load_step()) {
      guard_.begin_episode();
      ++counters_.load_steps;
      return false;
    }
    forget_scale();
    return true;
  }
  /// The regression step: screen the error, handle a detected change, update θ̂.
  Regression regress(const Vector& phi, Scalar y, const Timing& timing) noexcept {
    bool finite = std::isfinite(y);
    for (Scalar x : phi) finite = finite && std::isfinite(x);
    if (!finite) {
      ++counters_.rejected;
      return {false, false};
    }
    Scalar error = y - core_.predict(phi);
    bool change = false;
    if (screen_error(error, true, timing)) {
      const bool restart_on = p_.restart_filters_on_change && decoupled();
      const bool load_step = restart_on && is_load_step();
      if (load_step) ++counters_.load_steps;
      change = restart_on && !load_step;
      if (change) {
        forget_scale();  // the filters remember the old plant for ~6/λ_f: they start again
      } else {
        core_.reset_information();
        ++counters_.information_resets;
      }
    }
    if (!core_.update(phi, error)) {
      ++counters_.rejected;
      return {false, change};
    }
    ++counters_.updates;
    return {true, change};
  }
  /// Clips ε (counted if learn) and runs the detector on it; true on a detection.
  /// With learn = false (a sample the regression will not use) the scale is left alone.
  bool screen_error(Scalar& error, bool learn, const Timing& timing) noexcept {
    if (clip_.clip(error) && learn) ++counters_.clipped;
    const Scalar z = clip_.normalised_square(error);
    if (learn) clip_.learn(error, timing.scale_weight);
    return detector_.observe(z, timing.detector_weight, timing.holdoff);
  }
  /// A change of (A, B) with the restart: R forgets the scale of θ̂, s starts again.
  void forget_scale() noexcept {
    core_.forget_scale();
    ++counters_.information_resets;
    clip_.restart();  // the error scale of the old plant no longer applies
  }
  /// The load-step test (change_detector.hpp) with d̂ from the λ_f bank: the fast d̂
  /// absorbs an inertia change's model error within ~2/λ_d, before the detector
  /// fires, and would make it look like a load step.
  bool is_load_step() const noexcept {
    const Vector& theta = core_.estimate();
    Scalar load = observer_.load();
    if (has_load_filter() && bank_.constant() > Scalar(0.5)) {
      const Scalar d = robust::LoadObserver<Scalar>::closing_load(bank_, theta[0], theta[1], screen_.last_angle());
      if (std::isfinite(d)) load = d;
    }
    return robust::looks_like_load_step(load, observer_.trend(), theta[0], bank_.velocity(), theta[1],
                                        bank_.voltage(), p_.load_step_ratio);
  }
  /// d̂ from the load bank (λ_d) or the λ_f bank, with the current Â, B̂.
  void observe_load() noexcept {
    const auto& bank = has_load_filter() ? load_bank_ : bank_;
    const Vector& theta = core_.estimate();
    if (observer_.observe(bank, theta[0], theta[1], screen_.last_angle())) guard_.observed(observer_.load());
  }

  robust::LeastSquaresSettings<Scalar> settings() const noexcept {  // from p_ and b_, declared before core_
    return {p_.initial_estimate, p_.prior_covariance, p_.directional_forgetting, p_.information_trace_max,
            {p_.a_min, b_.b_min, -p_.load_max_rad_per_s2}, {p_.a_max, b_.b_max, p_.load_max_rad_per_s2}};
  }

  RobustEstimatorParameters<Scalar> p_{};
  BBounds<Scalar> b_{};
  robust::DirectionalLeastSquares<Scalar> core_{settings()};
  robust::StateVariableFilterBank<Scalar> bank_{p_.filter_bandwidth_rad_per_s};
  robust::StateVariableFilterBank<Scalar> load_bank_{p_.load_filter_bandwidth_rad_per_s};
  robust::LoadHighPass<Scalar> high_pass_{};
  robust::LoadObserver<Scalar> observer_{p_.load_max_rad_per_s2};
  robust::LoadStepGuard<Scalar> guard_{p_.load_step_threshold};
  robust::MeasurementScreen<Scalar> screen_{p_.glitch_threshold_rad};
  robust::OutlierClip<Scalar> clip_{p_.outlier_threshold};
  robust::ChangeDetector<Scalar> detector_{p_.change_threshold};
  RobustPhase phase_ = RobustPhase::idle;
  RobustPhase resume_ = RobustPhase::running;  // the phase after settling: rising or running
  int settle_left_ = 0;                        // samples the filters still settle
  RobustEstimatorCounters counters_{};
};

}  // namespace dcservo

// The field list (key, range, meaning) the constructor checks against.
#include "dcservo/robust_estimator_fields.hpp"
