// dcservo/robust/load_observer.hpp — the load estimate d̂ and its slow trend
// d̄_t (docs/robust-estimation.md, "Load decoupled from (A, B)").
//
// d̂ is the load that closes the filtered model with the current Â, B̂:
//   d̂ = (B̂ v_f − Â ω_f − (ω̇_f − ω₀ ċ_f))/c_f,   |d̂| ≤ load_max   [rad/s²]
// taken from a filter bank (state_variable_filter.hpp) once c_f > 0.5 (before,
// c_f is still rising after a restart and d̂ keeps its last value).
// The trend follows d̂ through the low-pass of the (A, B) regression's
// high-pass, d̄_t ← d̄_t + α(d̂ − d̄_t), α = 1 − e^(−λ_h Ts), once per sample
// (with d̂ of the previous sample). Every kSnapshotPeriodS = 0.2 s it is copied
// into a snapshot, so that at a restart of the filters d̄_t as it was 0.2–0.4 s
// before (before the change that caused the restart was detected) gives the
// load's transient d̄_t·c_h in the high-passed output (load_high_pass.hpp).
// Inputs: α, snapshot period [samples]; the bank, Â [1/s], B̂ [rad/s²/V],
// θ_m(k) [rad]. Preconditions: load_max ≥ 0.
#pragma once

#include <cmath>

#include "dcservo/robust/state_variable_filter.hpp"

namespace dcservo::robust {

template <typename Scalar>
class LoadObserver {
 public:
  /// Seconds between snapshots of the trend.
  static constexpr Scalar kSnapshotPeriodS = Scalar(0.2);

  LoadObserver() = default;
  explicit LoadObserver(Scalar load_max) noexcept : load_max_(load_max) {}

  /// d̂ = d̄_t = the snapshots = the initial load (clipped to ±load_max).
  void reset(Scalar initial_load) noexcept {
    load_ = clip(initial_load);
    trend_ = load_at_restart_ = recent_ = old_ = load_;
    age_ = 0;
  }
  /// d̂ from the bank; false (d̂ unchanged) while its c_f ≤ 0.5.
  bool observe(const StateVariableFilterBank<Scalar>& bank, Scalar a, Scalar b, Scalar angle_rad) noexcept {
    if (!(bank.constant() > Scalar(0.5))) return false;
    const Scalar d = closing_load(bank, a, b, angle_rad);
    if (std::isfinite(d)) load_ = d;
    load_ = clip(load_);
    return true;
  }
  /// d̂ set from elsewhere (the three-parameter regression's own θ̂₃).
  void set(Scalar load) noexcept { load_ = load; }
  /// One sample of the trend and its snapshots.
  void track(Scalar alpha, int snapshot_samples) noexcept {
    trend_ += alpha * (load_ - trend_);
    if (++age_ >= snapshot_samples) {
      age_ = 0;
      old_ = recent_;
      recent_ = trend_;
    }
  }
  /// The filters start again: the older snapshot becomes the load at the restart.
  void mark_restart() noexcept { load_at_restart_ = old_; }

  /// (B̂ v_f − Â ω_f − (ω̇_f − ω₀ ċ_f))/c_f for one bank.
  [[nodiscard]] static Scalar closing_load(const StateVariableFilterBank<Scalar>& bank, Scalar a, Scalar b,
                                           Scalar angle_rad) noexcept {
    const Scalar y = bank.acceleration(angle_rad);
    return (b * bank.voltage() - a * bank.velocity() - y) / bank.constant();
  }
  /// d̂ [rad/s²].
  [[nodiscard]] Scalar load() const noexcept { return load_; }
  /// d̄_t [rad/s²].
  [[nodiscard]] Scalar trend() const noexcept { return trend_; }
  /// d̄_t as it was 0.2–0.4 s before the last restart of the filters [rad/s²].
  [[nodiscard]] Scalar load_at_restart() const noexcept { return load_at_restart_; }

 private:
  [[nodiscard]] Scalar clip(Scalar x) const noexcept {
    return x < -load_max_ ? -load_max_ : (x > load_max_ ? load_max_ : x);
  }
  Scalar load_max_ = Scalar(1e5);
  Scalar load_ = Scalar(0), trend_ = Scalar(0), load_at_restart_ = Scalar(0);
  Scalar recent_ = Scalar(0), old_ = Scalar(0);
  int age_ = 0;
};

}  // namespace dcservo::robust
