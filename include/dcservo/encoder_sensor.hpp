// dcservo/encoder_sensor.hpp — the `encoder` sensor of docs/model.md §2.
//
//   θ_q(k) = Δ·floor((θ(k) + n(k)) / Δ),   Δ = 2π / counts_per_rev,
//            n(k) ~ N(0, noise_std_rad²) seeded (0 by default)
//   ω_m: θ_q through the filtered derivative ω_c s / (s + ω_c), discretised
//        with the bilinear (Tustin) transform, as Simulink's discrete
//        transfer function of the Quanser lab filter 50 s/(s+50):
//   ω_m(k) = a ω_m(k−1) + g (θ_q(k) − θ_q(k−1)),  a = (2 − ω_c Ts)/(2 + ω_c Ts),
//                                                  g = 2 ω_c / (2 + ω_c Ts).
// The first sample initialises the filter (ω_m(0) = 0).
// Preconditions: counts_per_rev ≥ 1, velocity_cutoff_rad_per_s > 0, noise_std_rad ≥ 0.
#pragma once

#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "dcservo/dc_motor.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/measurement.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct EncoderParameters {
  int counts_per_rev = 2048;
  Scalar velocity_cutoff_rad_per_s = Scalar(50);
  Scalar noise_std_rad = Scalar(0);
  std::uint64_t noise_seed = 1;
};

/// ω_m from a quantised angle: the Tustin-discretised ω_c s/(s + ω_c) above,
/// over the period since the previous angle. Also used where the counts come
/// from hardware (hardware_loop.hpp).
template <typename Scalar>
class FilteredDerivative {
 public:
  FilteredDerivative() = default;
  explicit FilteredDerivative(Scalar cutoff_rad_per_s) noexcept : cutoff_(cutoff_rad_per_s) {}
  void reset() noexcept {
    has_previous_ = false;
    velocity_ = Scalar(0);
  }
  /// ω_m(k) for θ_q(k), `period_s` after θ_q(k−1); the first call gives 0.
  [[nodiscard]] Scalar update(Scalar quantised_rad, Scalar period_s) noexcept {
    if (has_previous_) {
      if (!(period_s == period_s_)) {  // the coefficients of this period, kept until it changes
        const Scalar wc_ts = cutoff_ * period_s;
        a_ = (Scalar(2) - wc_ts) / (Scalar(2) + wc_ts);
        g_ = Scalar(2) * cutoff_ / (Scalar(2) + wc_ts);
        period_s_ = period_s;
      }
      velocity_ = a_ * velocity_ + g_ * (quantised_rad - previous_angle_);
    }
    previous_angle_ = quantised_rad;
    has_previous_ = true;
    return velocity_;
  }

 private:
  Scalar cutoff_ = Scalar(50);
  Scalar period_s_ = std::numeric_limits<Scalar>::quiet_NaN();  // the period a_ and g_ are for
  Scalar a_ = Scalar(0), g_ = Scalar(0);
  Scalar previous_angle_ = Scalar(0);
  Scalar velocity_ = Scalar(0);
  bool has_previous_ = false;
};

template <typename Scalar>
constexpr auto fields(FieldsOf<EncoderParameters<Scalar>>) noexcept {
  using P = EncoderParameters<Scalar>;
  return std::tuple{
      field("counts_per_rev", &P::counts_per_rev, "1", ranges::closed(1, 2147483647),
            "Encoder counts per revolution (quadrature)."),
      field("velocity_cutoff_rad_per_s", &P::velocity_cutoff_rad_per_s, "rad/s", ranges::positive,
            "ω_c of the velocity filter ω_c s/(s+ω_c)."),
      field("noise_std_rad", &P::noise_std_rad, "rad", ranges::nonnegative,
            "Gaussian angle noise added before quantisation."),
      field("noise_seed", &P::noise_seed, "1", ranges::closed(0, 9.007199254740992e15),
            "Seed of the noise generator."),
  };
}
static_assert(lists_every_member<EncoderParameters<double>>());

template <typename Scalar>
class EncoderSensor {
 public:
  EncoderSensor() = default;
  explicit EncoderSensor(const EncoderParameters<Scalar>& p) noexcept
      : parameters_(p),
        count_size_rad_(Scalar(6.283185307179586) / Scalar(p.counts_per_rev)),
        derivative_(p.velocity_cutoff_rad_per_s),
        noise_(p.noise_seed) {
    assert(check(p).ok());
  }

  void reset() noexcept {
    derivative_.reset();
    noise_.reset(parameters_.noise_seed);
  }
  /// Δ = 2π/counts_per_rev.
  [[nodiscard]] Scalar count_size_rad() const noexcept { return count_size_rad_; }
  /// Quantised angle θ_q = Δ·floor(θ/Δ) for a true angle (with noise added before quantising),
  /// bit for bit, with the division off the common path (it is on the loop's chain from θ to v):
  /// q = θ·(1/Δ) and the rounded quotient fl(θ/Δ) differ by at most 3 units of rounding of |q|, so
  /// where q lies farther than 8 of them (4ε|q|) from both neighbouring integers the two have the same
  /// floor; nearer (and for θ = 0, ±inf or NaN) the division decides.
  [[nodiscard]] Scalar quantise(Scalar angle_rad) const noexcept {
    const Scalar delta = count_size_rad();
    const Scalar q = angle_rad * inverse_count_size_;
    const Scalar f = std::floor(q);
    const Scalar margin = Scalar(4) * std::numeric_limits<Scalar>::epsilon() * std::abs(q);
    if (q - f > margin && (f + Scalar(1)) - q > margin) [[likely]] return delta * f;
    return delta * std::floor(angle_rad / delta);
  }

  [[nodiscard]] Measurement<Scalar> sample(const MotorState<Scalar>& truth, Scalar period_s) noexcept {
    Scalar angle = truth.angle_rad;
    if (parameters_.noise_std_rad > Scalar(0))
      angle += parameters_.noise_std_rad * Scalar(noise_.normal());
    const Scalar quantised = quantise(angle);
    return {quantised, derivative_.update(quantised, period_s)};
  }
  [[nodiscard]] const EncoderParameters<Scalar>& parameters() const noexcept { return parameters_; }

 private:
  EncoderParameters<Scalar> parameters_{};
  Scalar count_size_rad_ = Scalar(6.283185307179586) / Scalar(parameters_.counts_per_rev);
  Scalar inverse_count_size_ = Scalar(1) / count_size_rad_;  // 1/Δ, for quantise's common path
  FilteredDerivative<Scalar> derivative_{parameters_.velocity_cutoff_rad_per_s};
  GaussianNoise noise_{1};
};

}  // namespace dcservo
