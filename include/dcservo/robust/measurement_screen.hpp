// dcservo/robust/measurement_screen.hpp — which samples the robust estimator's
// filters may use (docs/robust-estimation.md, "Update", rejected samples).
//
// A sample is
//  - unusable: Ts ≤ 0, or Ts, v(k−1), θ_m or ω_m not finite;
//  - held: θ_m and ω_m bit-identical to the previous sample while ω_m ≠ 0 (a
//    held or stuck measurement: no sensor model produces it);
//  - a glitch: |θ_m(k) − θ̂_m(k)| > glitch_threshold, with the prediction
//    θ̂_m(k) = θ_m(k−1) + (θ_m(k−1) − θ_m(k−2)) (needs two samples since the
//    restart); the filters run on θ̂_m(k) instead, which becomes θ_m(k−1);
//  - a glitch run: the glitch makes more than max_run glitches in a row (the
//    angle really jumped);
//  - good otherwise.
// Inputs: θ_m [rad], ω_m [rad/s], v [V], Ts [s], max_run [samples].
// Preconditions: glitch_threshold > 0.
#pragma once

#include <cmath>

#include "dcservo/measurement.hpp"

namespace dcservo::robust {

enum class SampleVerdict { good, held, glitch, glitch_run };

template <typename Scalar>
class MeasurementScreen {
 public:
  MeasurementScreen() = default;
  explicit MeasurementScreen(Scalar glitch_threshold_rad) noexcept : glitch_threshold_(glitch_threshold_rad) {}

  /// Ts > 0 and every input finite.
  [[nodiscard]] static bool usable(const Measurement<Scalar>& m, Scalar voltage_v, Scalar ts) noexcept {
    return ts > Scalar(0) && std::isfinite(ts) && std::isfinite(voltage_v) && std::isfinite(m.angle_rad) &&
           std::isfinite(m.velocity_rad_per_s);
  }
  /// The history starts again at this sample.
  void restart(Scalar angle_rad, Scalar velocity_rad_per_s) noexcept {
    last_angle_ = older_angle_ = angle_rad;
    last_velocity_ = velocity_rad_per_s;
    history_ = 1;
    glitch_run_ = 0;
  }
  /// The verdict on a usable sample (counts a glitch into the run).
  SampleVerdict check(Scalar angle_rad, Scalar velocity_rad_per_s, int max_run) noexcept {
    if (angle_rad == last_angle_ && velocity_rad_per_s == last_velocity_ && velocity_rad_per_s != Scalar(0))
      return SampleVerdict::held;
    if (history_ >= 2 && std::abs(angle_rad - prediction()) > glitch_threshold_)
      return ++glitch_run_ > max_run ? SampleVerdict::glitch_run : SampleVerdict::glitch;
    return SampleVerdict::good;
  }
  /// θ̂_m(k) = θ_m(k−1) + (θ_m(k−1) − θ_m(k−2)) [rad].
  [[nodiscard]] Scalar prediction() const noexcept { return last_angle_ + (last_angle_ - older_angle_); }
  /// A good sample enters the history.
  void accept(Scalar angle_rad, Scalar velocity_rad_per_s) noexcept {
    glitch_run_ = 0;
    older_angle_ = last_angle_;
    last_angle_ = angle_rad;
    last_velocity_ = velocity_rad_per_s;
    if (history_ < 2) ++history_;
  }
  /// A glitch: its prediction enters the angle history.
  void accept_prediction() noexcept {
    const Scalar predicted = prediction();
    older_angle_ = last_angle_;
    last_angle_ = predicted;
  }
  /// θ_m(k−1) [rad]: the last angle the filters ran to.
  [[nodiscard]] Scalar last_angle() const noexcept { return last_angle_; }

 private:
  Scalar glitch_threshold_ = Scalar(0.05);
  Scalar last_angle_ = Scalar(0), older_angle_ = Scalar(0), last_velocity_ = Scalar(0);
  int history_ = 0, glitch_run_ = 0;
};

}  // namespace dcservo::robust
