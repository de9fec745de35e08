// dcservo/robust/load_step_guard.hpp — holds (A, B) while the load moves
// (docs/robust-estimation.md, "Load rejection configuration").
//
// A load step passes the high-pass s/(s + λ_h) as a transient −(d̂ − d̄_g)c_f in
// y_h, and the law answers the load with v, so the regression would read it as
// a change of B. With d̄_g the guard's own low-pass of d̂ at λ_h and s_d the
// running RMS of d̂ − d̄_g over quiet samples (time constant 0.5 s):
//   d̄_g ← d̄_g + α(d̂ − d̄_g),   moving ⇔ |d̂ − d̄_g| > κ_d s_d
// (d̄_g starts at the first d̂ after a restart; s_d at 1 rad/s²). The guard holds
// while moving, except
//  - during a pause of `holdoff` samples that pass the excitation gate, after
//    the start and after a change restart (d̂, computed with the prior's or the
//    old Â, B̂, moves with the motion then, and would hold the first
//    informative samples);
//  - after holding for 10/λ_h in a row (gaps shorter than a holdoff do not end
//    the run): a step's transient is down to e⁻¹⁰ by then, so what holds it is
//    an error of Â, B̂. It lets go, d̄_g starts again at d̂, and it pauses.
// A load-step episode (a detection inside the guard taken for a load step) lasts
// until the guard has been quiet for a holdoff.
// Inputs: d̂ [rad/s²], α = 1 − e^(−λ_h Ts), excited, holdoff [samples].
// Output: whether (A, B) are held this sample. Preconditions: κ_d > 0, λ_h > 0.
#pragma once

#include <cmath>

#include "dcservo/robust/sample_time.hpp"

namespace dcservo::robust {

template <typename Scalar>
class LoadStepGuard {
 public:
  /// The longest hold, in time constants 1/λ_h.
  static constexpr Scalar kMaxHoldTimeConstants = Scalar(10);
  /// τ [s] of the running RMS s_d.
  static constexpr Scalar kScaleTimeConstantS = Scalar(0.5);

  LoadStepGuard() = default;
  explicit LoadStepGuard(Scalar threshold) noexcept : threshold_(threshold) {}

  void reset() noexcept {
    level_ = Scalar(0);
    scale_ = Scalar(1);
    seen_ = false;
    paused_ = 0;
    episode_ = false;
    quiet_run_ = hold_run_ = 0;
  }
  /// The filters restarted: d̄_g starts again at the next d̂.
  void restart() noexcept { seen_ = false; }
  /// A new d̂ was observed.
  void observed(Scalar load) noexcept {
    if (seen_) return;
    seen_ = true;
    level_ = load;
  }
  /// Pause for a holdoff of excited samples (a change restart).
  void pause() noexcept { paused_ = 0; }
  /// Whether (A, B) are held this sample (header comment); updates d̄_g and s_d.
  bool holds(Scalar load, Scalar alpha, bool excited, Scalar ts, int holdoff) noexcept {
    bool holding = moving(load, alpha, ts);
    if (paused_ < holdoff && excited) ++paused_;
    if (paused_ < holdoff) holding = false;
    if (holding && Scalar(++hold_run_) > kMaxHoldTimeConstants / alpha) {
      level_ = load;
      paused_ = 0;
      holding = false;
    }
    return holding;
  }
  /// After holds(): a held sample.
  void held() noexcept { quiet_run_ = 0; }
  /// After holds(): a quiet sample.
  void quiet(int holdoff) noexcept {
    if (quiet_run_ < holdoff) ++quiet_run_;  // saturates: runs for weeks
    if (paused_ < holdoff || quiet_run_ >= holdoff) hold_run_ = 0;
    if (episode_ && quiet_run_ >= holdoff) episode_ = false;
  }
  /// A detection inside the guard was taken for a load step: no other until quiet.
  void begin_episode() noexcept { episode_ = true; }
  [[nodiscard]] bool in_episode() const noexcept { return episode_; }
  /// d̄_g [rad/s²].
  [[nodiscard]] Scalar level() const noexcept { return level_; }
  /// s_d [rad/s²].
  [[nodiscard]] Scalar scale() const noexcept { return scale_; }

 private:
  bool moving(Scalar load, Scalar alpha, Scalar ts) noexcept {
    if (!seen_) return false;
    const Scalar departure = load - level_;
    level_ += alpha * departure;
    const Scalar bound = threshold_ * scale_;
    const bool is_moving = std::abs(departure) > bound;
    if (!is_moving) {  // the scale learns from quiet samples only
      const Scalar w = memory_weight(kScaleTimeConstantS, ts);
      scale_ = std::sqrt((Scalar(1) - w) * scale_ * scale_ + w * departure * departure);
    }
    return is_moving;
  }

  Scalar threshold_ = Scalar(4);  // κ_d
  Scalar level_ = Scalar(0), scale_ = Scalar(1);
  bool seen_ = false, episode_ = false;
  int paused_ = 0;      // excited samples since the last pause began
  int quiet_run_ = 0;   // samples in a row the guard has not held
  int hold_run_ = 0;    // samples held since the guard was last quiet for a holdoff
};

}  // namespace dcservo::robust
