// dcservo/robust/load_high_pass.hpp — the high-pass H(s) = s/(s + λ_h) that
// keeps a constant load out of the (A, B) regression (docs/robust-estimation.md,
// "Load decoupled from (A, B)").
//
// With y = ω̇_f, φ = [−ω_f, v_f, −c_f] the filtered model y = −Aω_f + Bv_f − d c_f
// holds for H applied to each signal, and H[d c_f] = d H[c_f] vanishes once c_f
// has settled to 1 (d constant). H is realised as the signal minus its
// first-order low-pass, m ← m + α(x − m), α = 1 − e^(−λ_h Ts), on y, φ₁, φ₂, c_f:
//   y_h = y − m_y,   φ_h = [φ₁ − m₁, φ₂ − m₂, 0],   c_h = c_f − m_c
// (c_h is not 0 while c_f still rises after a restart; the estimator moves the
// load's transient d̄·c_h to the output).
// Inputs: α (dimensionless, 0 < α ≤ 1), y [rad/s²], φ₁ [rad/s], φ₂ [V], c_f [-].
// Output: the high-passed values. Preconditions: λ_h > 0.
#pragma once

#include <array>
#include <cmath>

namespace dcservo::robust {

template <typename Scalar>
class LoadHighPass {
 public:
  struct Output {
    Scalar y;                    // y_h [rad/s²]
    std::array<Scalar, 3> phi;   // [φ₁,h, φ₂,h, 0]
    Scalar constant;             // c_h
  };

  /// α = 1 − e^(−λ_h Ts): the low-pass weight of one sample.
  [[nodiscard]] static Scalar weight(Scalar highpass_rad_per_s, Scalar ts) noexcept {
    return Scalar(1) - std::exp(-highpass_rad_per_s * ts);
  }
  /// The low-passes at 0: the high-pass starts again with the filters it follows.
  void restart() noexcept { lowpass_ = {}; }
  /// One sample; returns the high-passed y, φ and c_f.
  Output advance(Scalar alpha, Scalar y, Scalar phi1, Scalar phi2, Scalar constant) noexcept {
    lowpass_[0] += alpha * (y - lowpass_[0]);
    lowpass_[1] += alpha * (phi1 - lowpass_[1]);
    lowpass_[2] += alpha * (phi2 - lowpass_[2]);
    lowpass_[3] += alpha * (constant - lowpass_[3]);
    return {y - lowpass_[0], {phi1 - lowpass_[1], phi2 - lowpass_[2], Scalar(0)}, constant - lowpass_[3]};
  }

 private:
  std::array<Scalar, 4> lowpass_{};  // low-passed y, φ₁, φ₂, c_f
};

}  // namespace dcservo::robust
