// dcservo/robust/change_detector.hpp — detection of a change of the plant from
// a sustained rise of the clipped prediction errors, and the test that tells a
// load step from a change of (A, B) (docs/robust-estimation.md, "Restart on a
// change of (A, B)").
//
// Detector, with z = ε̃²/s² (outlier_clip.hpp), w = Ts/τ_c:
//   m ← (1 − w) m + w z;   a change when m > threshold, then m = 1 and no
//   other detection for the holdoff (counted in the samples the detector sees).
// m ≈ 1 while the model fits (ε̃ ~ s); one outlier adds at most w κ² to m, so
// only a run of large errors (a parameter jump) crosses the threshold.
// Load-step test: a detected change is a load step, not a change of (A, B), when
//   |d̂ − d̄| > r (|Â ω_f| + |B̂ v_f|)
// (d̄ the λ_h low-pass of d̂): an inertia change leaves d̂, computed with the old
// Â, B̂, near d̄ (its model error (J/J′ − 1)(ω̇ + d) is small against the other
// terms), while a load step moves d̂ by the whole step.
// Inputs: z [-], w [-], holdoff [samples]; d̂, d̄ [rad/s²], Â [1/s], ω_f [rad/s],
// B̂ [rad/s²/V], v_f [V], r [-]. Preconditions: threshold > 1, 0 < w ≤ 1, r ≥ 0.
#pragma once

#include <cmath>

namespace dcservo::robust {

template <typename Scalar>
class ChangeDetector {
 public:
  ChangeDetector() = default;
  explicit ChangeDetector(Scalar threshold) noexcept : threshold_(threshold) {}

  void reset() noexcept {
    mean_ = Scalar(1);
    holdoff_ = 0;
  }
  /// One screened error; true when it completes a detection.
  bool observe(Scalar z, Scalar weight, int holdoff_samples) noexcept {
    mean_ = (Scalar(1) - weight) * mean_ + weight * z;
    if (holdoff_ > 0) {
      --holdoff_;
      return false;
    }
    if (!(mean_ > threshold_)) return false;
    mean_ = Scalar(1);
    holdoff_ = holdoff_samples;
    return true;
  }
  /// m, the running mean of z.
  [[nodiscard]] Scalar mean() const noexcept { return mean_; }

 private:
  Scalar threshold_ = Scalar(6);
  Scalar mean_ = Scalar(1);
  int holdoff_ = 0;
};

/// The load-step test of the header comment.
template <typename Scalar>
[[nodiscard]] bool looks_like_load_step(Scalar load, Scalar load_trend, Scalar a, Scalar velocity_f, Scalar b,
                                        Scalar voltage_f, Scalar ratio) noexcept {
  const Scalar terms = std::abs(a * velocity_f) + std::abs(b * voltage_f);
  return std::abs(load - load_trend) > ratio * terms;
}

}  // namespace dcservo::robust
