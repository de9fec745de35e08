// dcservo/robust_estimator.hpp — the estimator `method = "robust"`: least
// squares on state-variable-filter regressors built from the measured angle,
// with a load/bias term, excitation-gated directional forgetting, bounded
// information, outlier clipping and projection (docs/robust-estimation.md).
//
// Model (first order, L neglected, Eq. 3 plus a constant load):
//   ω̇ = −A ω + B v − d,   d = (τ_load + τ_c sgn ω)/J  [rad/s²]
// State-variable filter F(s) = λ_f²/(s + λ_f)², applied to θ_m, v and 1:
//   ω_f = s F θ_m,   ω̇_f = s² F θ_m,   v_f = F v,   c_f = F 1
// (no numerical differentiation; θ_m is linearly interpolated between
// samples, v held over each period, each filter integrated by RK4). Since F is
// linear and time invariant the model holds for the filtered signals:
//   y(k) = ω̇_f(k) = φ(k)ᵀ θ,  φ = [−ω_f, v_f, −c_f],  θ = [A, B, d]
// Update of the information R (starts at the prior R₀ = diag(1/P₀)):
//   r = φᵀR⁻¹φ;  R ← R + (1 − (1 − λ)/r) φ φᵀ   (forget only along the data, Kulhavý-style)
//   if tr R > tr_max then R ← R·tr_max/tr R;  θ̂ ← Π(θ̂ + R⁻¹ φ ε̃)
// where ε = y − φᵀθ̂, ε̃ = ε clipped to ±κ·s (s a running robust scale of ε),
// and Π clips Â to [a_min, a_max], B̂ to [b_min, b_max], d̂ to [−d_max, d_max].
// Load decoupling (load_highpass_rad_per_s = λ_h > 0, the default): the update
// above runs on y, φ₁, φ₂ passed through s/(s + λ_h), where a constant d·c_f
// vanishes, with φ₃ = 0 (θ = [A, B] only); the load then follows from the
// unfiltered relation every sample: d̂ = (B̂ v_f − Â ω_f − ω̇_f)/c_f. (With d in
// the regression a motor holding a load at rest sees only B v_f − d.)
// Load filter (load_filter_bandwidth_rad_per_s = λ_d > 0, off by default): d̂
// is computed as above from a second filter λ_d²/(s + λ_d)² on θ_m, v, 1, so
// that it follows a load step within ~2/λ_d instead of ~2/λ_f.
// Load-step guard (load_step_threshold = κ_d > 0, off by default): with d̄ the
// λ_h low-pass of d̂, no (A, B) update while |d̂ − d̄| > κ_d·(running RMS of
// d̂ − d̄): that transient passes the high-pass into y_h and, answered by the
// law's v, would be read as a change of B. The guard pauses for
// change_holdoff_samples excited samples after the start (d̂ from the prior's
// Â, B̂ moves with the motion) and after a change restart, and lets go after
// holding for 10/λ_h (a step's transient is down to e⁻¹⁰ by then), with d̄
// started again at d̂ and the same pause.
// Change restart (restart_filters_on_change, off by default): when the change
// detector fires and the event is not a load step (|d̂ − d̄| ≤ r·(|Â ω_f| +
// |B̂ v_f|), r = load_step_ratio, d̂ from the λ_f filters), the λ_f filters and
// the high-pass start again at (θ₀, ω₀) of that sample, so that the regression
// sees the new plant only. The information is not reset to R₀ but forgets the
// scale of θ̂ only: an inertia change scales A and B alike (A/B = k_m + bR/k_t
// does not depend on J), so with E = R − R₀ and u = θ̂,
//   E ← E − E u uᵀ E/(uᵀ E u)        (E u = 0 afterwards; what E knew of A/B stays)
// (the full reset to R₀ if rounding leaves less than half of R₀ along u). Inside
// the guard, a detection taken for a load step is the last until the guard has
// been quiet for change_holdoff_samples. A filter started at rest at θ₀ while the motor turns at ω₀ gives
// ω̇_f = F[ω̇] + ω₀ f(t), f = ċ_f its impulse response, so y = ω̇_f − ω₀ ċ_f is
// used (this also after a fault restart). Until c_f ≥ 0.5 no update is made
// (the prior alone would be fitted to the tiny regressors), the error scale s
// starts again, the load-step guard pauses, and the known transient of the
// load, d̄·HP[c_f] (d̄ as it was 200–400 samples before), is moved to y_h.
// Hence tr R ≤ tr_max and R stays positive definite (every update, reset and
// forgetting is checked by the LDLᵀ solve, a failed one is rejected): P = R⁻¹
// is finite and bounded for ever. (R ≥ R₀ is not kept: the trace cap scales
// R₀'s share too, and the forgetting weight is negative when r < 1 − λ.)
// Gates: no update while the data carry no excitation (|v_f| < v_gate and
// |ω_f| < ω_gate), while the filter settles (after start or a rejected sample),
// or on a rejected sample: non-finite data, a repeated (held/stuck) sample
// (θ_m, ω_m bit-identical to the previous sample with ω_m ≠ 0), or an angle
// jump above glitch_threshold_rad from the prediction θ_m(k−1) + (θ_m(k−1) −
// θ_m(k−2)). A rejected sample is replaced by the prediction in the filter;
// after max_rejected rejections in a row the filter restarts at the new angle.
// Inputs per sample: θ_m(k), ω_m(k), v(k−1) applied, Ts. noexcept,
// allocation-free. Preconditions: λ_f > 0, 0 < λ ≤ 1, P₀ > 0, a_min ≤ a_max,
// 0 < b_min ≤ b_max, d_max ≥ 0, tr_max > 0, change_holdoff_samples ≥ 0,
// 0 < restart_settle_level < 1 (c_f rises towards 1 and must reach it).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "dcservo/measurement.hpp"
#include "dcservo/parameter_estimate.hpp"

namespace dcservo {

template <typename Scalar>
struct RobustEstimatorParameters {
  Scalar filter_bandwidth_rad_per_s = Scalar(10);   // λ_f
  Scalar forgetting = Scalar(0.995);                // λ (directional)
  std::array<Scalar, 3> initial_estimate{Scalar(1), Scalar(100), Scalar(0)};      // Â, B̂, d̂
  std::array<Scalar, 3> initial_covariance{Scalar(100), Scalar(1e4), Scalar(1e4)};  // P₀ (diagonal prior)
  Scalar information_trace_max = Scalar(1e9);       // tr_max
  Scalar a_min = Scalar(0), a_max = Scalar(1e4);
  Scalar b_min = Scalar(1), b_max = std::numeric_limits<Scalar>::infinity();
  Scalar d_max = Scalar(1e5);
  Scalar voltage_gate_v = Scalar(0.002);            // v_gate
  Scalar velocity_gate_rad_per_s = Scalar(0.05);    // ω_gate
  Scalar outlier_threshold = Scalar(4);             // κ
  Scalar glitch_threshold_rad = Scalar(0.05);
  int max_rejected = 3;
  Scalar settle_time_constants = Scalar(6);         // settle for this many 1/λ_f
  Scalar change_threshold = Scalar(6);              // mean of ε̃²/s² that signals a change
  Scalar change_memory = Scalar(0.02);              // EMA weight of that mean
  /// No second detection within this many samples the detector sees (updates,
  /// and guarded samples when restart_filters_on_change is on); also the guard's
  /// pause after the start or a change restart, and the quiet run that ends a
  /// load-step episode.
  int change_holdoff_samples = 300;
  /// On a detected change, start the λ_f filters again from the current sample
  /// (with ω₀ for their free response), so the regression sees the new plant only.
  bool restart_filters_on_change = false;
  /// ... and skip the regression until c_f has risen to this level (the
  /// regressors are tiny before, and the prior alone would be fitted to them).
  Scalar restart_settle_level = Scalar(0.5);
  /// A change with |d̂ − d̄| > load_step_ratio·(|Â ω_f| + |B̂ v_f|) (d̂ from the
  /// λ_f filters) is taken for a load step: the information is reset (not inside the guard), the
  /// filters are not restarted.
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
  std::uint64_t updates = 0, unexcited = 0, settling = 0, rejected = 0, clipped = 0, restarts = 0, resets = 0,
                load_guarded = 0, change_restarts = 0,
                load_steps = 0;  // detections the restart's classifier took for a load step
};

template <typename Scalar>
class RobustEstimator {
 public:
  using Vector = std::array<Scalar, 3>;
  using Matrix = std::array<std::array<Scalar, 3>, 3>;

  RobustEstimator() { reset(); }
  explicit RobustEstimator(const RobustEstimatorParameters<Scalar>& p) noexcept : p_(p) { reset(); }

  void reset() noexcept {
    theta_ = p_.initial_estimate;
    load_ = theta_[2];
    project();
    load_mean_ = restart_load_ = load_mean_recent_ = load_mean_old_ = load_;
    load_mean_age_ = 0;
    information_ = {};
    lowpass_ = {};
    for (int i = 0; i < 3; ++i) {
      prior_[i] = Scalar(1) / p_.initial_covariance[i];
      information_[i][i] = prior_[i];
    }
    started_ = false;
    needs_restart_ = false;
    settle_pending_ = false;
    settle_ = 0;
    rejected_run_ = 0;
    history_ = 0;
    scale_ = Scalar(-1);
    detector_ = Scalar(1);
    holdoff_ = 0;
    load_seen_ = false;
    change_restart_ = change_settling_ = false;
    // the start is a change from the prior: d̂, computed with the prior's Â, B̂,
    // moves with the motion, and the guard would hold the first informative samples
    guard_pause_ = p_.change_holdoff_samples;
    load_episode_ = false;
    quiet_run_ = guard_run_ = 0;
    restart_velocity_ = load_restart_velocity_ = Scalar(0);
    load_slow_ = Scalar(0);
    load_scale_ = Scalar(1);
    counters_ = {};
    update_covariance();
  }

  /// One sample k. Returns true if θ̂ was updated.
  bool update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar ts) noexcept {
    const Scalar angle = m.angle_rad, velocity = m.velocity_rad_per_s;
    if (!(ts > Scalar(0)) || !std::isfinite(ts) || !std::isfinite(previous_voltage_v)) return reject_and_restart();
    if (!std::isfinite(angle) || !std::isfinite(velocity)) return reject_and_restart();
    if (!started_ || needs_restart_) {
      if (started_) ++counters_.restarts;
      restart(angle, velocity, started_);
      return false;
    }
    if (angle == last_angle_ && velocity == last_velocity_ && velocity != Scalar(0)) return reject_and_restart();
    Scalar input = angle;
    if (history_ >= 2) {
      const Scalar predicted = last_angle_ + (last_angle_ - older_angle_);
      if (std::abs(angle - predicted) > p_.glitch_threshold_rad) {
        if (++rejected_run_ > p_.max_rejected) {
          ++counters_.restarts;
          restart(angle, velocity, true);
          return false;
        }
        ++counters_.rejected;
        // keep the filters running on the prediction; hold the angle history
        advance(previous_voltage_v, predicted, ts);
        older_angle_ = last_angle_;
        last_angle_ = predicted;
        settle_ = settle_samples(ts);
        return false;
      }
    }
    rejected_run_ = 0;
    advance(previous_voltage_v, input, ts);
    older_angle_ = last_angle_;
    last_angle_ = angle;
    last_velocity_ = velocity;
    if (history_ < 2) ++history_;
    if (settle_ > 0) {
      --settle_;
      ++counters_.settling;
      return false;
    }
    if (change_settling_) {  // regressors still rising after a change restart
      if (constant_filter_[0] < p_.restart_settle_level) {
        ++counters_.settling;
        return false;
      }
      change_settling_ = false;
    }
    const Scalar lf = p_.filter_bandwidth_rad_per_s;
    const Scalar y = lf * lf * (input - theta_filter_[0]) - Scalar(2) * lf * theta_filter_[1] -
                     restart_velocity_ * constant_filter_[1];
    const Vector phi{-theta_filter_[1], voltage_filter_[0], -constant_filter_[0]};
    if (!(p_.load_highpass_rad_per_s > Scalar(0))) {
      if (std::abs(phi[1]) < p_.voltage_gate_v && std::abs(phi[0]) < p_.velocity_gate_rad_per_s) {
        ++counters_.unexcited;
        return false;
      }
      const bool updated = regress(phi, y);
      load_ = theta_[2];
      return updated;
    }
    // Decoupled load: (A, B) from the high-passed relation, in which a
    // constant d·c_f vanishes; then d̂ from the unfiltered relation.
    const Scalar alpha = Scalar(1) - std::exp(-p_.load_highpass_rad_per_s * ts);
    lowpass_[0] += alpha * (y - lowpass_[0]);
    lowpass_[1] += alpha * (phi[0] - lowpass_[1]);
    lowpass_[2] += alpha * (phi[1] - lowpass_[2]);
    lowpass_[3] += alpha * (constant_filter_[0] - lowpass_[3]);
    const Vector phi_h{phi[0] - lowpass_[1], phi[1] - lowpass_[2], Scalar(0)};
    // c_f is constant only once the filters have settled; until then the load leaves
    // −d·HP[c_f] in y_h, taken out with d̄ as it was when the filters (re)started.
    const Scalar load_h = restart_load_ * (constant_filter_[0] - lowpass_[3]);
    load_mean_ += alpha * (load_ - load_mean_);
    if (++load_mean_age_ >= kLoadSnapshotSamples) {  // d̄ as it was 200–400 samples ago: before a change is detected
      load_mean_age_ = 0;
      load_mean_old_ = load_mean_recent_;
      load_mean_recent_ = load_mean_;
    }
    bool updated = false;
    const bool guarded = p_.load_step_threshold > Scalar(0);
    if (guarded) observe_load();  // the guard needs d̂ before it decides
    const bool excited =
        !(std::abs(phi_h[1]) < p_.voltage_gate_v && std::abs(phi_h[0]) < p_.velocity_gate_rad_per_s);
    bool holding = guarded && load_moving(alpha);
    // after the start or a change restart d̂, computed with the prior's or the old
    // Â, B̂, moves with the motion: the guard pauses for a holdoff of samples that
    // carry information
    if (guard_pause_ > 0 && excited) --guard_pause_;
    if (guard_pause_ > 0) holding = false;
    // A load step's transient in y_h is down to e⁻¹⁰ after 10/λ_h: a guard that holds
    // longer is not watching a load step (Â, B̂ are off, and d̂ moves with the motion).
    // It lets go and pauses as after a change restart, and d̄ starts again at d̂.
    if (holding && Scalar(++guard_run_) > kGuardTimeConstants / alpha) {
      load_slow_ = load_;
      guard_pause_ = p_.change_holdoff_samples;
      holding = false;
    }
    if (holding) {
      ++counters_.load_guarded;
      // (A, B) are held, but a change of (A, B) must still be seen: d̂, computed with
      // the old Â, B̂, then moves with the motion and would hold them for good
      // A load step keeps the error up while the guard hides its transient from the
      // regression: after one detection taken for a load step, no other until the
      // guard has been quiet for a holdoff.
      Scalar error = y - lowpass_[0] + load_h - dot(phi_h, theta_);
      if (p_.restart_filters_on_change && !load_episode_ && std::isfinite(error) && screen(error, false)) {
        if (load_stepped()) {
          load_episode_ = true;
          ++counters_.load_steps;
        } else {
          forget_scale();
          scale_ = Scalar(-1);
          change_restart_ = true;
        }
      }
      quiet_run_ = 0;
    } else {
      if (quiet_run_ < p_.change_holdoff_samples) ++quiet_run_;  // (saturates: runs for weeks)
      if (guard_pause_ > 0 || quiet_run_ >= p_.change_holdoff_samples) guard_run_ = 0;
      if (load_episode_ && quiet_run_ >= p_.change_holdoff_samples) load_episode_ = false;
      if (!excited) {
        ++counters_.unexcited;
      } else {
        updated = regress(phi_h, y - lowpass_[0] + load_h);
      }
    }
    if (updated || !guarded) observe_load();  // d̂ with the current Â, B̂
    if (change_restart_) {
      restart_regression_filters(angle, velocity);
      ++counters_.change_restarts;
      change_settling_ = true;
      guard_pause_ = p_.change_holdoff_samples;
    }
    return updated;
  }

  /// The regression step for a given regressor and output (exposed for tests).
  bool regress(const Vector& phi, Scalar y) noexcept {
    for (Scalar x : phi)
      if (!std::isfinite(x)) return reject();
    if (!std::isfinite(y)) return reject();
    Scalar error = y - dot(phi, theta_);
    if (screen(error)) {
      // the filters remember the old plant for ~6/λ_f: start them again from now
      const bool restart_on = p_.restart_filters_on_change && p_.load_highpass_rad_per_s > Scalar(0);
      const bool load_step = restart_on && load_stepped();
      if (load_step) ++counters_.load_steps;
      change_restart_ = restart_on && !load_step;
      if (change_restart_) {
        forget_scale();
        scale_ = Scalar(-1);  // the error scale of the old plant no longer applies
      } else {
        reset_information();
      }
    }

    // Directional forgetting (Kulhavý): R ← R − (1 − λ) φφᵀ/(φᵀR⁻¹φ) + φφᵀ removes a
    // share 1 − λ of the information along φ only; wᵀRw is unchanged for w ⊥ φ.
    Vector p_phi{};
    if (!solve(information_, phi, p_phi)) return reject();
    const Scalar r = dot(phi, p_phi);
    Scalar keep = Scalar(1);
    if (r > Scalar(0) && std::isfinite(r)) keep = Scalar(1) - (Scalar(1) - p_.forgetting) / r;
    Matrix e = information_;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e[i][j] += keep * phi[i] * phi[j];
    symmetrise(e);
    Vector gain{};
    if (!solve(e, phi, gain)) {  // lost definiteness by rounding: plain update
      e = information_;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) e[i][j] += phi[i] * phi[j];
      symmetrise(e);
      if (!solve(e, phi, gain)) return reject();
    }
    const Scalar trace = e[0][0] + e[1][1] + e[2][2];
    if (trace > p_.information_trace_max) {
      const Scalar s = p_.information_trace_max / trace;
      for (auto& row : e)
        for (auto& x : row) x *= s;
      if (!solve(e, phi, gain)) return reject();
    }
    Vector next = theta_;
    for (int i = 0; i < 3; ++i) next[i] += gain[i] * error;
    for (Scalar x : next)
      if (!std::isfinite(x)) return reject();
    information_ = e;
    theta_ = next;
    project();
    update_covariance();
    ++counters_.updates;
    return true;
  }

  /// A change of inertia (a restart): E = R − R₀ forgets what it knew along θ̂ =
  /// [Â, B̂, 0] and keeps the rest, E ← E − E u uᵀ E/(uᵀ E u) with u = θ̂ (the
  /// Schur complement: E u = 0 afterwards, the information on A/B stays). The
  /// result is positive semidefinite, so R = R₀ + E stays positive definite; if
  /// rounding leaves less than half of R₀'s share along u (float with a large
  /// E), the information is reset to R₀ instead. (Public for tests, like regress.)
  void forget_scale() noexcept {
    // In the decoupled regression (the only one that restarts) φ₃ = 0, so E is
    // the 2×2 block E_AB, and the complement is computed in closed form, positive
    // semidefinite by construction: E_AB ← det(E_AB)/(uᵀE u) · w wᵀ, w = [B̂, −Â] ⊥ u.
    const Scalar a = theta_[0], b = theta_[1];
    const Scalar e00 = information_[0][0] - prior_[0], e11 = information_[1][1] - prior_[1];
    const Scalar e01 = information_[0][1];
    const Scalar ueu = a * a * e00 + Scalar(2) * a * b * e01 + b * b * e11;
    const Scalar det = e00 * e11 - e01 * e01;
    const Scalar c = det > Scalar(0) ? det / ueu : Scalar(0);
    if (!(ueu > Scalar(0)) || !std::isfinite(c)) {
      reset_information();
      return;
    }
    Matrix r = information_;
    r[0][0] = prior_[0] + c * b * b;
    r[1][1] = prior_[1] + c * a * a;
    r[0][1] = r[1][0] = -c * a * b;
    // what is left along u must not fall below the prior's share (rounding, float, huge E)
    const Scalar left = a * a * r[0][0] + Scalar(2) * a * b * r[0][1] + b * b * r[1][1];
    const Scalar prior_left = a * a * prior_[0] + b * b * prior_[1];
    Vector probe{};
    if (!(left >= Scalar(0.5) * prior_left) || !solve(r, Vector{Scalar(1), Scalar(1), Scalar(1)}, probe)) {
      reset_information();
      return;
    }
    information_ = r;
    ++counters_.resets;
    update_covariance();
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept { return {theta_[0], theta_[1]}; }
  /// d̂ [rad/s²]: load (and Coulomb) torque over J.
  [[nodiscard]] Scalar load_estimate() const noexcept { return load_; }
  /// d̂ − d̄ [rad/s²]: how far d̂ is from its λ_h low-pass (a load still changing).
  [[nodiscard]] Scalar load_change_estimate() const noexcept { return load_ - load_slow_; }
  /// Â, B̂, d̂.
  [[nodiscard]] Vector parameters_estimate() const noexcept { return {theta_[0], theta_[1], load_}; }
  /// Diagonal of P = R⁻¹ (Â, B̂, d̂).
  [[nodiscard]] const Vector& covariance_diagonal() const noexcept { return covariance_; }
  [[nodiscard]] const Matrix& information() const noexcept { return information_; }
  [[nodiscard]] const RobustEstimatorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const RobustEstimatorParameters<Scalar>& parameters() const noexcept { return p_; }

 private:
  static Scalar dot(const Vector& a, const Vector& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  static Vector multiply(const Matrix& m, const Vector& v) noexcept {
    return {dot(m[0], v), dot(m[1], v), dot(m[2], v)};
  }
  static void symmetrise(Matrix& m) noexcept {
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) m[i][j] = m[j][i] = Scalar(0.5) * (m[i][j] + m[j][i]);
  }
  /// Solves r x = b for the symmetric positive definite 3×3 r by LDLᵀ (false if not SPD).
  static bool solve(const Matrix& r, const Vector& b, Vector& x) noexcept {
    const Scalar d0 = r[0][0];
    if (!(d0 > Scalar(0))) return false;
    const Scalar l10 = r[1][0] / d0, l20 = r[2][0] / d0;
    const Scalar d1 = r[1][1] - l10 * l10 * d0;
    if (!(d1 > Scalar(0))) return false;
    const Scalar l21 = (r[2][1] - l20 * l10 * d0) / d1;
    const Scalar d2 = r[2][2] - l20 * l20 * d0 - l21 * l21 * d1;
    if (!(d2 > Scalar(0))) return false;
    const Scalar z0 = b[0], z1 = b[1] - l10 * z0, z2 = b[2] - l20 * z0 - l21 * z1;
    const Scalar x2 = z2 / d2;
    const Scalar x1 = z1 / d1 - l21 * x2;
    const Scalar x0 = z0 / d0 - l10 * x1 - l20 * x2;
    x = {x0, x1, x2};
    return std::isfinite(x0) && std::isfinite(x1) && std::isfinite(x2);
  }
  void update_covariance() noexcept {
    const Matrix& r = information_;
    for (int i = 0; i < 3; ++i) {
      Vector unit{Scalar(0), Scalar(0), Scalar(0)};
      unit[i] = Scalar(1);
      Vector column{};
      covariance_[i] = solve(r, unit, column) ? column[i] : Scalar(1) / prior_[i];
    }
  }
  /// Load-step guard: true while d̂ departs from its λ_h low-pass d̄ by more than
  /// κ_d running RMS of that departure. A load step passes the high-pass as a
  /// transient −(d̂ − d̄)c_f in y_h that the regression would read as a change of
  /// (A, B) (the law answers the load with v, so it correlates with v_fh); while
  /// it lasts, (A, B) are held. d̄ always follows d̂, so the guard ends with the
  /// transient (about 1/λ_h·ln(|Δd|/(κ_d s_d)) after a step Δd).
  bool load_moving(Scalar alpha) noexcept {
    if (!load_seen_) return false;
    const Scalar departure = load_ - load_slow_;
    load_slow_ += alpha * departure;
    const Scalar bound = p_.load_step_threshold * load_scale_;
    const bool moving = std::abs(departure) > bound;
    if (!moving) {  // the scale learns from quiet samples only
      constexpr Scalar kMemory = Scalar(0.002);
      load_scale_ = std::sqrt((Scalar(1) - kMemory) * load_scale_ * load_scale_ + kMemory * departure * departure);
    }
    return moving;
  }
  /// Clips the prediction error to ±κ·s (s: running RMS of the clipped error,
  /// started at the first error) and runs the change detector on it: true when
  /// a sustained rise of the clipped error against s (a parameter jump, not a
  /// single outlier) signals a change, at most once per holdoff.
  /// With learn = false (a sample the regression will not use) s is left alone.
  bool screen(Scalar& error, bool learn = true) noexcept {
    if (scale_ < Scalar(0)) scale_ = std::abs(error) + Scalar(1);
    const Scalar bound = p_.outlier_threshold * scale_;
    if (std::abs(error) > bound) {
      error = error > Scalar(0) ? bound : -bound;
      if (learn) ++counters_.clipped;
    }
    const Scalar z = error * error / (scale_ * scale_);
    detector_ = (Scalar(1) - p_.change_memory) * detector_ + p_.change_memory * z;
    if (learn) {
      constexpr Scalar kScaleMemory = Scalar(0.002);
      scale_ = std::sqrt((Scalar(1) - kScaleMemory) * scale_ * scale_ + kScaleMemory * error * error);
      if (scale_ < Scalar(1e-3)) scale_ = Scalar(1e-3);
    }
    if (holdoff_ > 0) {  // the holdoff counts the samples the detector sees
      --holdoff_;
      return false;
    }
    if (!(detector_ > p_.change_threshold)) return false;
    detector_ = Scalar(1);
    holdoff_ = p_.change_holdoff_samples;
    return true;
  }
  /// The information back to the prior R₀ (a detected change).
  void reset_information() noexcept {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) information_[i][j] = i == j ? prior_[i] : Scalar(0);
    ++counters_.resets;
    update_covariance();
  }
  /// A detected change is a load step, not a change of (A, B), when d̂ has left
  /// its low-pass d̄ by more than load_step_ratio of the model's other terms:
  /// |d̂ − d̄| > r (|Â ω_f| + |B̂ v_f|). (An inertia change leaves d̂, computed with
  /// the old Â, B̂, near d̄; a load step moves it by the whole step.)
  /// d̂ is taken from the λ_f filters even when the load filter λ_d runs: the fast
  /// d̂ absorbs the model error of an inertia change within ~2/λ_d, before the
  /// detector fires, and would make it look like a load step.
  bool load_stepped() const noexcept {
    const Scalar terms = std::abs(theta_[0] * theta_filter_[1]) + std::abs(theta_[1] * voltage_filter_[0]);
    Scalar load = load_;
    if (has_load_filter() && constant_filter_[0] > Scalar(0.5)) {
      const Scalar d = filtered_load(p_.filter_bandwidth_rad_per_s, theta_filter_, voltage_filter_[0],
                                     constant_filter_[0], restart_velocity_ * constant_filter_[1]);
      if (std::isfinite(d)) load = d;
    }
    return std::abs(load - load_mean_) > p_.load_step_ratio * terms;
  }
  /// d̂ = (B̂ v_f − Â ω_f − ω̇_f)/c_f: the load that closes the filtered model.
  /// Computed from the load filter λ_d, or from the λ_f filters when λ_d = 0.
  void observe_load() noexcept {
    const bool own = has_load_filter();
    const Scalar ld = own ? p_.load_filter_bandwidth_rad_per_s : p_.filter_bandwidth_rad_per_s;
    const auto& angle_f = own ? load_theta_filter_ : theta_filter_;
    const Scalar voltage_f = own ? load_voltage_filter_[0] : voltage_filter_[0];
    const Scalar c = own ? load_constant_filter_[0] : constant_filter_[0];
    if (!(c > Scalar(0.5))) return;  // c_f still rising after a restart
    const Scalar free = own ? load_restart_velocity_ * load_constant_filter_[1]
                            : restart_velocity_ * constant_filter_[1];
    const Scalar d = filtered_load(ld, angle_f, voltage_f, c, free);
    if (std::isfinite(d)) load_ = d;
    project();
    if (!load_seen_) {
      load_seen_ = true;
      load_slow_ = load_;
    }
  }
  /// (B̂ v_f − Â ω_f − ω̇_f)/c_f for one filter of bandwidth λ (ω̇_f less its free response).
  Scalar filtered_load(Scalar lambda, const std::array<Scalar, 2>& angle_f, Scalar voltage_f, Scalar c,
                       Scalar free) const noexcept {
    const Scalar y = lambda * lambda * (last_angle_ - angle_f[0]) - Scalar(2) * lambda * angle_f[1] - free;
    return (theta_[1] * voltage_f - theta_[0] * angle_f[1] - y) / c;
  }
  void project() noexcept {
    auto clip = [](Scalar x, Scalar lo, Scalar hi) { return x < lo ? lo : (x > hi ? hi : x); };
    theta_[0] = clip(theta_[0], p_.a_min, p_.a_max);
    theta_[1] = clip(theta_[1], p_.b_min, p_.b_max);
    theta_[2] = clip(theta_[2], -p_.d_max, p_.d_max);
    load_ = clip(load_, -p_.d_max, p_.d_max);
  }
  bool reject() noexcept {
    ++counters_.rejected;
    return false;
  }
  /// A sample the filters could not use: restart them at the next good one.
  bool reject_and_restart() noexcept {
    needs_restart_ = true;
    return reject();
  }
  int settle_samples(Scalar ts) const noexcept {
    const Scalar n = p_.settle_time_constants / (p_.filter_bandwidth_rad_per_s * ts);
    return n > Scalar(1e6) ? 1000000 : int(n) + 1;
  }
  /// Filters at rest at the angle θ (steady state of F); after a fault they must settle.
  void restart(Scalar angle, Scalar velocity, bool settle) noexcept {
    restart_regression_filters(angle, velocity);
    load_seen_ = false;
    load_theta_filter_ = {angle, Scalar(0)};
    load_voltage_filter_ = {Scalar(0), Scalar(0)};
    load_constant_filter_ = {Scalar(0), Scalar(0)};
    load_restart_velocity_ = restart_velocity_;
    last_angle_ = older_angle_ = angle;
    last_velocity_ = velocity;
    history_ = 1;
    rejected_run_ = 0;
    started_ = true;
    needs_restart_ = false;
    settle_ = 0;
    settle_pending_ = settle;
  }
  /// The λ_f filters (and the high-pass behind them) at rest at the angle θ₀, with
  /// ω₀ kept for their free response: started so, the filter's ω̇_f is
  /// F[ω̇] + ω₀ f(t) with f = ċ_f its impulse response, and the model holds for
  /// ω̇_f − ω₀ ċ_f from the first sample on (no settling; ω₀ = 0 if not finite).
  void restart_regression_filters(Scalar angle, Scalar velocity) noexcept {
    theta_filter_ = {angle, Scalar(0)};
    voltage_filter_ = {Scalar(0), Scalar(0)};
    constant_filter_ = {Scalar(0), Scalar(0)};
    lowpass_ = {};
    restart_velocity_ = std::isfinite(velocity) ? velocity : Scalar(0);
    restart_load_ = load_mean_old_;
    change_restart_ = false;
  }
  /// One period of the three filters: θ linear from θ(k−1) to θ(k), v and 1 held.
  void advance(Scalar voltage, Scalar angle, Scalar ts) noexcept {
    if (settle_pending_) {
      settle_ = settle_samples(ts);
      settle_pending_ = false;
    }
    const Scalar lf = p_.filter_bandwidth_rad_per_s;
    rk4(theta_filter_, last_angle_, angle, lf, ts);
    rk4(voltage_filter_, voltage, voltage, lf, ts);
    rk4(constant_filter_, Scalar(1), Scalar(1), lf, ts);
    if (!has_load_filter()) return;
    const Scalar ld = p_.load_filter_bandwidth_rad_per_s;
    rk4(load_theta_filter_, last_angle_, angle, ld, ts);
    rk4(load_voltage_filter_, voltage, voltage, ld, ts);
    rk4(load_constant_filter_, Scalar(1), Scalar(1), ld, ts);
  }
  bool has_load_filter() const noexcept { return p_.load_filter_bandwidth_rad_per_s > Scalar(0); }
  /// x₁' = x₂, x₂' = λ²(u − x₁) − 2λ x₂ with u linear from u0 to u1; two RK4 steps.
  static void rk4(std::array<Scalar, 2>& x, Scalar u0, Scalar u1, Scalar lf, Scalar ts) noexcept {
    const Scalar l2 = lf * lf, l2x = Scalar(2) * lf;
    auto f = [&](Scalar a, Scalar b, Scalar u, Scalar& da, Scalar& db) {
      da = b;
      db = l2 * (u - a) - l2x * b;
    };
    constexpr int kSteps = 2;
    const Scalar h = ts / Scalar(kSteps);
    for (int s = 0; s < kSteps; ++s) {
      const Scalar ua = u0 + (u1 - u0) * Scalar(s) / Scalar(kSteps);
      const Scalar ub = u0 + (u1 - u0) * (Scalar(s) + Scalar(0.5)) / Scalar(kSteps);
      const Scalar uc = u0 + (u1 - u0) * Scalar(s + 1) / Scalar(kSteps);
      Scalar a1, b1, a2, b2, a3, b3, a4, b4;
      f(x[0], x[1], ua, a1, b1);
      f(x[0] + Scalar(0.5) * h * a1, x[1] + Scalar(0.5) * h * b1, ub, a2, b2);
      f(x[0] + Scalar(0.5) * h * a2, x[1] + Scalar(0.5) * h * b2, ub, a3, b3);
      f(x[0] + h * a3, x[1] + h * b3, uc, a4, b4);
      x[0] += h / Scalar(6) * (a1 + Scalar(2) * (a2 + a3) + a4);
      x[1] += h / Scalar(6) * (b1 + Scalar(2) * (b2 + b3) + b4);
    }
  }

  RobustEstimatorParameters<Scalar> p_{};
  Vector theta_{};
  Vector prior_{};
  Vector covariance_{};
  Matrix information_{};
  std::array<Scalar, 2> theta_filter_{}, voltage_filter_{}, constant_filter_{};
  std::array<Scalar, 2> load_theta_filter_{}, load_voltage_filter_{}, load_constant_filter_{};  // λ_d
  std::array<Scalar, 4> lowpass_{};  // low-passed y, φ₁, φ₂, c_f (their high-pass is the signal minus this)
  Scalar restart_velocity_ = Scalar(0), load_restart_velocity_ = Scalar(0);  // ω₀ of the last filter restart
  static constexpr int kLoadSnapshotSamples = 200;
  Scalar load_mean_recent_ = Scalar(0), load_mean_old_ = Scalar(0);
  int load_mean_age_ = 0;
  Scalar restart_load_ = Scalar(0), load_mean_ = Scalar(0);  // d̄ (λ_h low-pass of d̂) at the last restart, and now
  Scalar load_ = Scalar(0);  // d̂ reported (λ_h > 0: from the unfiltered relation; θ̂₃ is then the regression's own)
  bool change_restart_ = false, change_settling_ = false;
  int guard_pause_ = 0;  // samples the load-step guard stays off after the start or a change restart
  bool load_episode_ = false;  // a detection in the guard was taken for a load step; no other until quiet
  int quiet_run_ = 0;          // samples in a row the guard has not held
  int guard_run_ = 0;          // samples the guard has held since it was last quiet for a holdoff
  static constexpr Scalar kGuardTimeConstants = Scalar(10);  // the guard holds at most 10/λ_h
  Scalar last_angle_ = Scalar(0), older_angle_ = Scalar(0), last_velocity_ = Scalar(0);
  Scalar scale_ = Scalar(-1);
  Scalar detector_ = Scalar(1);
  int holdoff_ = 0;
  Scalar load_slow_ = Scalar(0), load_scale_ = Scalar(1);  // d̄ and the RMS of d̂ − d̄
  bool load_seen_ = false;
  int settle_ = 0, rejected_run_ = 0, history_ = 0;
  bool started_ = false, needs_restart_ = false, settle_pending_ = false;
  RobustEstimatorCounters counters_{};
};

}  // namespace dcservo
