// dcservo/lqr_controller.hpp — LQR tracking law on the error model (paper
// Eqs. 34–36; docs/model.md §8 with its erratum on Eq. 37).
//
//   e = [θ_d − θ_m, ω_d − ω_m]ᵀ,   v_cmd = −K e + r_ff,
//   r_ff = (A_n ω_d + ω̇_d) / B_n  (consistent feed-forward; Eq. 37 as printed
//   cannot cancel w).
// K comes from continuous_riccati.hpp (lqr_gain) for the nominal model
// A_e = [0 1; 0 −A_n], B_e = [0; −B_n]. Preconditions: B_n > 0, finite K.
#pragma once

#include <array>
#include <cassert>
#include <cmath>

#include "dcservo/control_input.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct LqrParameters {
  std::array<Scalar, 2> gain{};         // K = [k₁, k₂]
  Scalar nominal_a_per_s = Scalar(0);   // A_n
  Scalar nominal_b = Scalar(1);         // B_n [rad/s² per V]
};

template <typename Scalar>
constexpr auto fields(FieldsOf<LqrParameters<Scalar>>) noexcept {
  using P = LqrParameters<Scalar>;
  return std::tuple{internal(&P::gain, "K, solved from the weights (continuous_riccati.hpp)."),
                    internal(&P::nominal_a_per_s, "A_n of the nominal model."),
                    internal(&P::nominal_b, "B_n of the nominal model.")};
}
static_assert(lists_every_member<LqrParameters<double>>());

/// What the law needs of its (internal, keyless) members: K and A_n finite,
/// B_n finite and > 0 (the feed-forward divides by it).
template <typename Scalar>
constexpr Violation relations(const LqrParameters<Scalar>& p) noexcept {
  for (int n = 0; n < 2; ++n)
    if (!ranges::real.contains(double(p.gain[n])))
      return {"gain", double(p.gain[n]), ranges::real, "K must be finite", n};
  if (!ranges::real.contains(double(p.nominal_a_per_s)))
    return {"nominal_a_per_s", double(p.nominal_a_per_s), ranges::real, "A_n must be finite"};
  if (!ranges::positive.contains(double(p.nominal_b)))
    return {"nominal_b", double(p.nominal_b), ranges::positive, "B_n must be finite and > 0"};
  return {};
}

/// The weights K is solved for: Q = diag(q₁, q₂), R = r_weight.
template <typename Scalar>
struct LqrWeights {
  std::array<Scalar, 2> q{Scalar(1000), Scalar(1)};
  Scalar r_weight = Scalar(1);
};

template <typename Scalar>
constexpr auto fields(FieldsOf<LqrWeights<Scalar>>) noexcept {
  using P = LqrWeights<Scalar>;
  return std::tuple{field("q", &P::q, "", ranges::nonnegative, "LQR state weights Q = diag(q₁, q₂)."),
                    field("r_weight", &P::r_weight, "", ranges::positive, "LQR input weight R.")};
}
static_assert(lists_every_member<LqrWeights<double>>());

template <typename Scalar>
class LqrController {
 public:
  LqrController() = default;
  explicit LqrController(const LqrParameters<Scalar>& p) noexcept : parameters_(p) { assert(check(p).ok()); }
  void reset() noexcept { signals_ = {}; }

  [[nodiscard]] Scalar update(const ControlInput<Scalar>& in) noexcept {
    const Scalar e1 = in.reference.angle_rad - in.measurement.angle_rad;
    const Scalar e2 = in.reference.velocity_rad_per_s - in.measurement.velocity_rad_per_s;
    signals_.e1_rad = e1;
    signals_.e2_rad_per_s = e2;
    const auto& p = parameters_;
    const Scalar feed_forward =
        (p.nominal_a_per_s * in.reference.velocity_rad_per_s + in.reference.acceleration_rad_per_s2) /
        p.nominal_b;
    return -(p.gain[0] * e1 + p.gain[1] * e2) + feed_forward;
  }
  [[nodiscard]] const ControllerSignals<Scalar>& signals() const noexcept { return signals_; }
  [[nodiscard]] const LqrParameters<Scalar>& parameters() const noexcept { return parameters_; }

 private:
  LqrParameters<Scalar> parameters_{};
  ControllerSignals<Scalar> signals_{};
};

}  // namespace dcservo
