// dcservo/robust/state_variable_filter.hpp — the state-variable filter bank
// F(s) = λ²/(s + λ)² applied to the measured angle θ_m, the applied voltage v
// and the constant 1 (docs/robust-estimation.md, "Model and regressors").
//
// Each filter is x₁' = x₂, x₂' = λ²(u − x₁) − 2λ x₂, integrated over one
// period by two RK4 steps, θ_m linear between samples, v and 1 held (what the
// plant sees). Outputs, with x the states of the angle filter:
//   ω_f = x₂ = sFθ_m [rad/s],   v_f = Fv [V],   c_f = F1 [-],   ċ_f [1/s]
//   ω̇_f − ω₀ċ_f = λ²(θ_m − x₁) − 2λ x₂ − ω₀ ċ_f   [rad/s²]
// A bank restarted at rest at θ₀ while the motor turns at ω₀ gives
// ω̇_f = F[ω̇] + ω₀ f(t), f = ċ_f its impulse response, so the model holds for
// ω̇_f − ω₀ ċ_f from the first sample on (ω₀ = 0 if not finite).
// No numerical differentiation: the derivatives are filter states.
// Inputs per period: v [V] held, θ_m(k−1) → θ_m(k) [rad], Ts [s].
// Preconditions: λ > 0, λ·Ts ≤ 1 (RK4 well inside its stability region).
#pragma once

#include <array>
#include <cmath>

namespace dcservo::robust {

template <typename Scalar>
class StateVariableFilterBank {
 public:
  StateVariableFilterBank() = default;
  explicit StateVariableFilterBank(Scalar bandwidth_rad_per_s) noexcept : lambda_(bandwidth_rad_per_s) {}

  /// All three filters at rest at the angle θ₀ (steady state of F), ω₀ kept for their free response.
  void restart(Scalar angle_rad, Scalar velocity_rad_per_s) noexcept {
    angle_ = {angle_rad, Scalar(0)};
    voltage_ = {Scalar(0), Scalar(0)};
    constant_ = {Scalar(0), Scalar(0)};
    free_velocity_ = std::isfinite(velocity_rad_per_s) ? velocity_rad_per_s : Scalar(0);
  }
  /// One period: θ linear from angle_from to angle_to, v and 1 held.
  void advance(Scalar voltage_v, Scalar angle_from_rad, Scalar angle_to_rad, Scalar ts) noexcept {
    rk4(angle_, angle_from_rad, angle_to_rad, ts);
    rk4(voltage_, voltage_v, voltage_v, ts);
    rk4(constant_, Scalar(1), Scalar(1), ts);
  }

  [[nodiscard]] Scalar bandwidth() const noexcept { return lambda_; }
  /// ω_f = sFθ_m [rad/s].
  [[nodiscard]] Scalar velocity() const noexcept { return angle_[1]; }
  /// v_f = Fv [V].
  [[nodiscard]] Scalar voltage() const noexcept { return voltage_[0]; }
  /// c_f = F1: rises from 0 after a restart towards 1.
  [[nodiscard]] Scalar constant() const noexcept { return constant_[0]; }
  /// ω̇_f − ω₀ ċ_f [rad/s²] with the angle θ_m(k) the filter has just reached.
  [[nodiscard]] Scalar acceleration(Scalar angle_rad) const noexcept {
    return lambda_ * lambda_ * (angle_rad - angle_[0]) - Scalar(2) * lambda_ * angle_[1] -
           free_velocity_ * constant_[1];
  }

 private:
  /// x₁' = x₂, x₂' = λ²(u − x₁) − 2λ x₂ with u linear from u0 to u1; two RK4 steps.
  void rk4(std::array<Scalar, 2>& x, Scalar u0, Scalar u1, Scalar ts) const noexcept {
    const Scalar lf = lambda_;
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

  Scalar lambda_ = Scalar(10);
  std::array<Scalar, 2> angle_{}, voltage_{}, constant_{};
  Scalar free_velocity_ = Scalar(0);  // ω₀ of the last restart
};

}  // namespace dcservo::robust
