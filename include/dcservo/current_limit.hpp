// dcservo/current_limit.hpp — the driver's current limit as modes of the
// hybrid plant (docs/model.md §1, "Driver current limit"; dc_motor.hpp steps them).
//
// A driver with current limit I_max holds |i| ≤ I_max by lowering the voltage
// it applies. Held at i = σ I_max (σ = ±1), L di/dt = 0, so the driver applies
//   v_a = σ R I_max + k_m ω
// and the shaft sees the constant torque k_t σ I_max:
//   J ω̇ = k_t σ I_max − b ω − τ_f − τ_load     (τ_f = s τ_c sliding with sign s; stuck: ω ≡ 0)
// i.e. ω̇ = −β ω + α with β = b/J, α = (k_t σ I_max − τ_load − s τ_c)/J, whose
// closed form is (β > 0; β = 0 gives ω₀ + α t)
//   ω(t) = ω∞ + (ω₀ − ω∞) e^{−βt},  ω∞ = α/β,
//   Δθ(t) = ω∞ t + (ω₀ − ω∞)(1 − e^{−βt})/β,
//   ∫ω² dt = ω∞² t + 2 ω∞ (ω₀ − ω∞)(1 − e^{−βt})/β + (ω₀ − ω∞)²(1 − e^{−2βt})/(2β).
// ω is monotone in t, so each guard of a held mode changes sign at most once.
// Rules (`held_entry`): a hold starts when |i| reaches I_max with the command
// pushing outward, and lasts while the push σ(v − σ R I_max − k_m ω) is > 0.
// Energy over a held piece of length h: electrical ∫v_a i dt = R I_max² h +
// k_m σ I_max Δθ, resistive R I_max² h. All functions are noexcept, in double.
#pragma once

#include <cmath>

namespace dcservo {

/// The ω flow of a held mode from ω₀ (header comment); `stuck` keeps ω ≡ 0.
struct HeldCurrentFlow {
  double beta = 0.0, alpha = 0.0, omega0 = 0.0;
  bool stuck = false;

  [[nodiscard]] double velocity(double t) const noexcept {
    if (stuck) return 0.0;
    if (beta == 0.0) return omega0 + alpha * t;
    const double inf = alpha / beta;
    return inf + (omega0 - inf) * std::exp(-beta * t);
  }
  [[nodiscard]] double angle(double t) const noexcept {
    if (stuck) return 0.0;
    if (beta == 0.0) return omega0 * t + 0.5 * alpha * t * t;
    const double inf = alpha / beta;
    return inf * t - (omega0 - inf) * std::expm1(-beta * t) / beta;
  }
  /// ∫₀^t ω² dt (the viscous work is b times this).
  [[nodiscard]] double velocity_squared_integral(double t) const noexcept {
    if (stuck) return 0.0;
    if (beta == 0.0) return omega0 * omega0 * t + omega0 * alpha * t * t + alpha * alpha * t * t * t / 3.0;
    const double inf = alpha / beta, e = omega0 - inf;
    return inf * inf * t - 2.0 * inf * e * std::expm1(-beta * t) / beta -
           e * e * std::expm1(-2.0 * beta * t) / (2.0 * beta);
  }
};

/// The push of the command against a hold at σ I_max: σ(v − σ R I_max − k_m ω) (> 0: the hold lasts).
[[nodiscard]] inline double held_push(int sigma, double v, double r, double km, double limit_a, double omega) noexcept {
  return double(sigma) * (v - double(sigma) * r * limit_a - km * omega);
}

/// The hold a state starts a piece in: σ when i is at (or beyond) σ I_max and the command pushes outward, else 0.
[[nodiscard]] inline int held_entry(double current_a, double omega, double v, double r, double km,
                                    double limit_a) noexcept {
  if (current_a >= limit_a && held_push(1, v, r, km, limit_a, omega) > 0.0) return 1;
  if (current_a <= -limit_a && held_push(-1, v, r, km, limit_a, omega) > 0.0) return -1;
  return 0;
}

}  // namespace dcservo
