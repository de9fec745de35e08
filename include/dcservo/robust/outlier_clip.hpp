// dcservo/robust/outlier_clip.hpp — clipping of the prediction error to a
// multiple of its running robust scale (docs/robust-estimation.md, "Update").
//
//   ε̃ = clip(ε, ±κ s),   s ← max(√((1 − w) s² + w ε̃²), 10⁻³),   w = Ts/τ_s
// s starts at |ε| + 1 with the first error after a restart (the old plant's
// scale would clip every new error), then learns from the clipped errors with
// the time constant τ_s = 0.5 s (kScaleTimeConstantS). A single outlier moves
// s by at most w·κ²s², so it cannot open the bound for the next one.
// Inputs: ε [rad/s²], w. Output: ε̃ and z = ε̃²/s² (before s learns from ε̃),
// which the change detector reads. Preconditions: κ > 0.
#pragma once

#include <cmath>

namespace dcservo::robust {

template <typename Scalar>
class OutlierClip {
 public:
  /// τ_s [s]: the memory of the running scale s.
  static constexpr Scalar kScaleTimeConstantS = Scalar(0.5);

  OutlierClip() = default;
  explicit OutlierClip(Scalar threshold) noexcept : threshold_(threshold) {}

  /// s starts again at the next error.
  void restart() noexcept { started_ = false; }
  /// Clips ε to ±κ s; true if it was clipped.
  bool clip(Scalar& error) noexcept {
    if (!started_) {
      scale_ = std::abs(error) + Scalar(1);
      started_ = true;
    }
    const Scalar bound = threshold_ * scale_;
    if (!(std::abs(error) > bound)) return false;
    error = error > Scalar(0) ? bound : -bound;
    return true;
  }
  /// z = ε̃²/s².
  [[nodiscard]] Scalar normalised_square(Scalar error) const noexcept { return error * error / (scale_ * scale_); }
  /// s learns from the clipped error ε̃ with the weight w = Ts/τ_s.
  void learn(Scalar error, Scalar weight) noexcept {
    scale_ = std::sqrt((Scalar(1) - weight) * scale_ * scale_ + weight * error * error);
    if (scale_ < Scalar(1e-3)) scale_ = Scalar(1e-3);
  }
  /// s [rad/s²] (meaningful once an error has been clipped).
  [[nodiscard]] Scalar scale() const noexcept { return scale_; }

 private:
  Scalar threshold_ = Scalar(4);  // κ
  Scalar scale_ = Scalar(1);
  bool started_ = false;
};

}  // namespace dcservo::robust
