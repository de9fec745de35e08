// dcservo/dc_motor.hpp — the simulated DC motor (plant truth), docs/model.md §1.
//
//   L di/dt = v − R i − k_m ω                                  (Eq. 1)
//   J dω/dt = k_t i − b ω − τ_c tanh(ω/ω_ε) − τ_load            (Eq. 2 + friction, load)
//   dθ/dt  = ω
//
// Inputs: armature voltage v [V], held constant over one controller period
// (zero-order hold), the period Ts [s]. Outputs: θ [rad], ω [rad/s], i [A],
// and energy accumulators integrated with the state:
//   electrical ∫v·i dt, resistive ∫R i² dt, friction ∫(bω² + τ_c tanh(ω/ω_ε)ω) dt,
//   load ∫τ_load ω dt  [J].
// Energy balance: electrical = resistive + friction + load + Δ(½Jω²) + Δ(½Li²).
//
// Integration (`Integrator`):
// - `rk4` (default): classical RK4 with `substeps` equal steps per period.
//   Precondition: r·h ≤ kMaxStableElectricalStep, h = Ts/substeps, with r the
//   stiffest rate max(R/L, (b + τ_c/ω_ε)/J) (MotorParameters::stiffest_rate_per_s)
//   (checked by `is_step_stable`; the scenario loader refuses configurations
//   that fail it).
// - `exact_zoh`: with τ_c = 0 the plant is linear, and for v and τ_load
//   constant over the period the exact solution is
//     z = [ω, i, v, 1],  [ω, i](k+1) = Φ z(k),  θ(k+1) = θ(k) + g_θ·z(k),
//     Δq = g_q·z(k)  (charge ∫i dt),  electrical += v·Δq,  load += τ_load·(θ(k+1) − θ(k)),
//     resistive += zᵀ W_R z,  friction += zᵀ W_b z,
//   where [Φ; g_θ; g_q] are rows of e^{F Ts} for the augmented generator F
//   (θ and q appended as pure integrators) and W_R = R ∫₀^Ts e^{F₄ᵀt} e_i e_iᵀ e^{F₄t} dt,
//   W_b = b ∫ … e_ω e_ωᵀ … (Van Loan's block exponential). All energy
//   accumulators are then exact too, and the balance holds to rounding. The
//   coefficients are computed in double (matrix_exponential.hpp) when the
//   parameters or Ts change (`prepare`, `set_parameters`, or the first `step`
//   with a new Ts), not per sample. No stability limit on Ts, and no overflow
//   for any R/L·Ts (the Gramians are doubled up from Ts/2^s when needed).
//   Coulomb friction (tanh) is nonlinear: with τ_c ≠ 0 (or coefficients that
//   are not finite; the loader refuses those) `exact_zoh` falls back to RK4 with `substeps` and
//   `uses_exact_zoh()` reports false; then the RK4 precondition applies.
// A parameter change (inertia, load) keeps θ, ω, i continuous in both modes.
// `EnergyTerms::electrical` integrates only the electrical energy (what the
// closed loop's figures use) and leaves resistive, friction and load at 0;
// θ, ω, i and the electrical energy are bit-identical to `EnergyTerms::all`.
// All member functions are noexcept and allocation-free.
#pragma once

#include <array>
#include <cassert>
#include <cmath>

#include "dcservo/inline.hpp"
#include "dcservo/matrix_exponential.hpp"
#include "dcservo/motor_parameters.hpp"

namespace dcservo {

/// Largest (R/L)·h for which RK4 on the electrical pole is accepted. RK4's
/// real-axis stability limit is ≈ 2.785; 2.5 keeps a margin (docs/model.md §1).
inline constexpr double kMaxStableElectricalStep = 2.5;

/// Up to this ‖F₄‖₁·Ts the exact-ZOH Gramians come from one Van Loan exponential.
inline constexpr double kDirectGramianNorm = 16.0;

/// How DcMotor::step integrates one period.
enum class Integrator { rk4, exact_zoh };
constexpr std::array<EnumText<Integrator>, 2> enum_table(EnumTag<Integrator>) noexcept {
  return {{{"rk4", Integrator::rk4}, {"exact-zoh", Integrator::exact_zoh}}};
}

template <typename Scalar>
struct MotorState {
  Scalar angle_rad = Scalar(0);
  Scalar velocity_rad_per_s = Scalar(0);
  Scalar current_a = Scalar(0);
};

/// Which energy accumulators DcMotor integrates (the energy balance needs `all`).
enum class EnergyTerms { all, electrical };

template <typename Scalar>
struct MotorEnergy {
  Scalar electrical_j = Scalar(0);
  Scalar resistive_j = Scalar(0);
  Scalar friction_j = Scalar(0);
  Scalar load_j = Scalar(0);
};

/// Exact ZOH coefficients for one parameter set and period (see dc_motor.hpp).
/// Every row acts on z = [ω, i, v, 1].
template <typename Scalar>
struct ZohCoefficients {
  using Row = std::array<Scalar, 4>;
  Row velocity{}, current{}, angle{}, charge{};  // ω⁺, i⁺, Δθ, Δq
  std::array<Row, 4> resistive{}, friction{};    // W_R, W_b (symmetric)
  Scalar load_torque_nm = Scalar(0);
  bool has_friction = false;  // b ≠ 0
  bool ok = false;
};

/// Computes the exact ZOH coefficients; `ok = false` if τ_c ≠ 0 or they are not finite.
template <typename Scalar>
[[nodiscard]] ZohCoefficients<Scalar> exact_zoh_coefficients(const MotorParameters<Scalar>& p,
                                                             double period_s) noexcept {
  ZohCoefficients<Scalar> out;
  if (!(double(p.coulomb_friction_nm) == 0.0) || !(period_s > 0.0) || !p.is_valid()) return out;
  const double ts = period_s;
  const double r = double(p.resistance_ohm), l = double(p.inductance_h);
  const double kt = double(p.torque_constant_nm_per_a), km = double(p.backemf_constant_v_s_per_rad);
  const double j = double(p.inertia_kgm2), b = double(p.viscous_friction_nm_s_per_rad);
  const double load = double(p.load_torque_nm);
  // F₄ on z = [ω, i, v, 1]; v and 1 are constant over the period.
  SquareMatrix<4> f4{};
  f4[0] = {-b / j, kt / j, 0.0, -load / j};
  f4[1] = {-km / l, -r / l, 1.0 / l, 0.0};
  // F₆ on [ω, i, v, 1, θ, q]: θ' = ω, q' = i.
  SquareMatrix<6> f6{};
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t m = 0; m < 4; ++m) f6[n][m] = f4[n][m] * ts;
  f6[4][0] = ts;
  f6[5][1] = ts;
  const auto e6 = matrix_exponential(f6);
  if (!e6.ok) return out;
  for (std::size_t m = 0; m < 4; ++m) {
    out.velocity[m] = Scalar(e6.value[0][m]);
    out.current[m] = Scalar(e6.value[1][m]);
    out.angle[m] = Scalar(e6.value[4][m]);
    out.charge[m] = Scalar(e6.value[5][m]);
  }
  // Van Loan: e^{[−F₄ᵀ, Q; 0, F₄]h} = [·, G; 0, e^{F₄h}],  ∫₀^h e^{F₄ᵀt} Q e^{F₄t} dt = (e^{F₄h})ᵀ G.
  // The −F₄ᵀ block grows like e^{(R/L)h} (overflow beyond R/L·h ≈ 709, lost
  // digits long before): for ‖F₄‖₁·Ts > kDirectGramianNorm the Gramian is
  // computed at h = Ts/2^s with ‖F₄‖₁·h ≤ 1 and doubled s times,
  //   W(2h) = W(h) + e^{F₄ᵀh} W(h) e^{F₄h},
  // which stays accurate and finite for any R/L·Ts (the plant is stable).
  auto van_loan = [&](std::size_t index, double h, SquareMatrix<4>& w, SquareMatrix<4>& phi) {
    SquareMatrix<8> c{};
    for (std::size_t n = 0; n < 4; ++n)
      for (std::size_t m = 0; m < 4; ++m) {
        c[n][m] = -f4[m][n] * h;
        c[4 + n][4 + m] = f4[n][m] * h;
      }
    c[index][4 + index] = h;
    const auto e8 = matrix_exponential(c);
    if (!e8.ok) return false;
    for (std::size_t n = 0; n < 4; ++n)
      for (std::size_t m = 0; m < 4; ++m) {
        double sum = 0.0;
        for (std::size_t k = 0; k < 4; ++k) sum += e8.value[4 + k][4 + n] * e8.value[k][4 + m];
        w[n][m] = sum;
        phi[n][m] = e8.value[4 + n][4 + m];
      }
    return true;
  };
  auto gramian = [&](std::size_t index, double weight, std::array<typename ZohCoefficients<Scalar>::Row, 4>& w) {
    SquareMatrix<4> g{}, phi{};
    double norm = 0.0;  // ‖F₄‖₁·Ts
    for (std::size_t m = 0; m < 4; ++m) {
      double sum = 0.0;
      for (std::size_t n = 0; n < 4; ++n) sum += std::abs(f4[n][m]) * ts;
      norm = sum > norm ? sum : norm;
    }
    bool ok = norm <= kDirectGramianNorm && van_loan(index, ts, g, phi);
    if (!ok) {
      int halvings = 0;  // ‖F₄‖₁·h ≤ 1: no growth, no cancellation in the Van Loan blocks
      while (std::ldexp(norm, -halvings) > 1.0 && halvings < kMaxSquarings) ++halvings;
      if (!van_loan(index, std::ldexp(ts, -halvings), g, phi)) return false;
      for (int n = 0; n < halvings; ++n) {
        const SquareMatrix<4> grown = detail::multiply(detail::transpose(phi), detail::multiply(g, phi));
        for (std::size_t a = 0; a < 4; ++a)
          for (std::size_t c = 0; c < 4; ++c) g[a][c] += grown[a][c];
        phi = detail::multiply(phi, phi);
      }
    }
    for (std::size_t n = 0; n < 4; ++n)
      for (std::size_t m = 0; m < 4; ++m) {
        if (!std::isfinite(g[n][m])) return false;
        w[n][m] = Scalar(weight * g[n][m]);
      }
    return true;
  };
  if (!gramian(1, r, out.resistive)) return out;
  out.has_friction = b != 0.0;
  if (out.has_friction && !gramian(0, b, out.friction)) return out;
  out.load_torque_nm = p.load_torque_nm;
  out.ok = true;
  return out;
}

template <typename Scalar>
class DcMotor {
 public:
  DcMotor() = default;
  DcMotor(const MotorParameters<Scalar>& parameters, int substeps, Integrator integrator = Integrator::rk4,
          EnergyTerms energy_terms = EnergyTerms::all) noexcept
      : parameters_(parameters), substeps_(substeps < 1 ? 1 : substeps), integrator_(integrator),
        balance_terms_(energy_terms == EnergyTerms::all) {
    assert(check(parameters).ok());
  }

  /// True when RK4 with this many substeps is stable at period Ts.
  [[nodiscard]] static bool is_step_stable(const MotorParameters<Scalar>& p, double period_s,
                                           int substeps) noexcept {
    return substeps >= 1 &&
           double(p.stiffest_rate_per_s()) * period_s / substeps <= kMaxStableElectricalStep;
  }
  /// Smallest substep count that `is_step_stable` accepts.
  [[nodiscard]] static int min_stable_substeps(const MotorParameters<Scalar>& p,
                                               double period_s) noexcept {
    const double n = std::ceil(double(p.stiffest_rate_per_s()) * period_s / kMaxStableElectricalStep);
    return n < 2147483647.0 ? int(n) : 2147483647;  // saturates instead of overflowing
  }
  /// True when `exact_zoh` integrates these parameters exactly (τ_c = 0, valid set);
  /// otherwise it falls back to RK4.
  [[nodiscard]] static bool is_linear(const MotorParameters<Scalar>& p) noexcept {
    return p.coulomb_friction_nm == Scalar(0) && p.is_valid();
  }

  void reset(const MotorState<Scalar>& state = {}) noexcept {
    state_ = state;
    energy_ = {};
  }
  /// Change parameters from now on; the state stays continuous. With
  /// `exact_zoh` the coefficients are recomputed here once Ts is known.
  void set_parameters(const MotorParameters<Scalar>& parameters) noexcept {
    assert(check(parameters).ok());
    parameters_ = parameters;
    zoh_.ok = false;
    if (integrator_ == Integrator::exact_zoh && zoh_period_s_ > 0.0) prepare(zoh_period_s_);
  }
  /// Precomputes the `exact_zoh` coefficients for period Ts (otherwise done
  /// by the first `step` with that Ts). No effect with `rk4`.
  void prepare(double period_s) noexcept {
    if (integrator_ != Integrator::exact_zoh) return;
    zoh_period_s_ = period_s;
    zoh_ = exact_zoh_coefficients(parameters_, period_s);
  }

  /// Integrate one period Ts with v held constant.
  DCSERVO_ALWAYS_INLINE void step(Scalar voltage_v, Scalar period_s) noexcept {
    if (integrator_ == Integrator::exact_zoh && double(period_s) == zoh_period_s_ && zoh_.ok) [[likely]] {
      zoh_step(voltage_v);
      return;
    }
    step_slow(voltage_v, period_s);
  }

 private:
  /// `step` other than exact ZOH at the prepared period: a new period, or RK4.
  DCSERVO_NOINLINE void step_slow(Scalar voltage_v, Scalar period_s) noexcept {
    if (integrator_ == Integrator::exact_zoh) {
      if (double(period_s) != zoh_period_s_) prepare(double(period_s));
      if (zoh_.ok) {
        zoh_step(voltage_v);
        return;
      }
    }
    const Scalar h = period_s / Scalar(substeps_);
    // With τ_c = 0 the tanh term is skipped: τ_c·tanh(·) would add ±0, so the
    // result is bit-identical, only cheaper.
    const bool coulomb = parameters_.coulomb_friction_nm != Scalar(0);
    if (coulomb && balance_terms_) for (int s = 0; s < substeps_; ++s) rk4<true, true>(voltage_v, h);
    else if (coulomb) for (int s = 0; s < substeps_; ++s) rk4<true, false>(voltage_v, h);
    else if (balance_terms_) for (int s = 0; s < substeps_; ++s) rk4<false, true>(voltage_v, h);
    else for (int s = 0; s < substeps_; ++s) rk4<false, false>(voltage_v, h);
  }

 public:
  [[nodiscard]] const MotorState<Scalar>& state() const noexcept { return state_; }
  [[nodiscard]] const MotorEnergy<Scalar>& energy() const noexcept { return energy_; }
  [[nodiscard]] const MotorParameters<Scalar>& parameters() const noexcept { return parameters_; }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  [[nodiscard]] Integrator integrator() const noexcept { return integrator_; }
  [[nodiscard]] EnergyTerms energy_terms() const noexcept {
    return balance_terms_ ? EnergyTerms::all : EnergyTerms::electrical;
  }
  /// True when the last `prepare` gave exact ZOH coefficients (integrator
  /// `exact_zoh`, τ_c = 0); false means steps use RK4.
  [[nodiscard]] bool uses_exact_zoh() const noexcept {
    return integrator_ == Integrator::exact_zoh && zoh_.ok;
  }
  [[nodiscard]] const ZohCoefficients<Scalar>& zoh_coefficients() const noexcept { return zoh_; }

  /// ½Jω² + ½Li² [J].
  [[nodiscard]] Scalar stored_energy_j() const noexcept {
    return Scalar(0.5) * parameters_.inertia_kgm2 * state_.velocity_rad_per_s *
               state_.velocity_rad_per_s +
           Scalar(0.5) * parameters_.inductance_h * state_.current_a * state_.current_a;
  }

 private:
  struct Derivative {
    Scalar d_angle, d_velocity, d_current, d_el, d_res, d_fric, d_load;
  };
  template <bool kCoulomb>
  Derivative derivative(Scalar v, Scalar omega, Scalar i) const noexcept {
    const auto& p = parameters_;
    Scalar friction_torque = p.viscous_friction_nm_s_per_rad * omega;
    if constexpr (kCoulomb)
      friction_torque = friction_torque +
                        p.coulomb_friction_nm * std::tanh(omega / p.coulomb_smoothing_rad_per_s);
    Derivative d;
    d.d_angle = omega;
    d.d_velocity =
        (p.torque_constant_nm_per_a * i - friction_torque - p.load_torque_nm) / p.inertia_kgm2;
    d.d_current = (v - p.resistance_ohm * i - p.backemf_constant_v_s_per_rad * omega) /
                  p.inductance_h;
    d.d_el = v * i;
    d.d_res = p.resistance_ohm * i * i;
    d.d_fric = friction_torque * omega;
    d.d_load = p.load_torque_nm * omega;
    return d;
  }
  template <bool kCoulomb, bool kBalance>
  void rk4(Scalar v, Scalar h) noexcept {
    const Scalar w0 = state_.velocity_rad_per_s, i0 = state_.current_a;
    const Scalar half = Scalar(0.5) * h;
    const Derivative k1 = derivative<kCoulomb>(v, w0, i0);
    const Derivative k2 = derivative<kCoulomb>(v, w0 + half * k1.d_velocity, i0 + half * k1.d_current);
    const Derivative k3 = derivative<kCoulomb>(v, w0 + half * k2.d_velocity, i0 + half * k2.d_current);
    const Derivative k4 = derivative<kCoulomb>(v, w0 + h * k3.d_velocity, i0 + h * k3.d_current);
    const Scalar sixth = h / Scalar(6);
    auto comb = [&](auto member) {
      return sixth * (k1.*member + Scalar(2) * (k2.*member + k3.*member) + k4.*member);
    };
    state_.angle_rad += comb(&Derivative::d_angle);
    state_.velocity_rad_per_s += comb(&Derivative::d_velocity);
    state_.current_a += comb(&Derivative::d_current);
    energy_.electrical_j += comb(&Derivative::d_el);
    if constexpr (kBalance) {
      energy_.resistive_j += comb(&Derivative::d_res);
      energy_.friction_j += comb(&Derivative::d_fric);
      energy_.load_j += comb(&Derivative::d_load);
    }
  }

  static Scalar dot(const typename ZohCoefficients<Scalar>::Row& row, const std::array<Scalar, 4>& z) noexcept {
    return row[0] * z[0] + row[1] * z[1] + row[2] * z[2] + row[3] * z[3];
  }
  static Scalar quadratic(const std::array<typename ZohCoefficients<Scalar>::Row, 4>& w,
                          const std::array<Scalar, 4>& z) noexcept {
    return z[0] * dot(w[0], z) + z[1] * dot(w[1], z) + z[2] * dot(w[2], z) + z[3] * dot(w[3], z);
  }
  DCSERVO_ALWAYS_INLINE void zoh_step(Scalar v) noexcept {
    const std::array<Scalar, 4> z{state_.velocity_rad_per_s, state_.current_a, v, Scalar(1)};
    const Scalar d_angle = dot(zoh_.angle, z);
    state_.velocity_rad_per_s = dot(zoh_.velocity, z);
    state_.current_a = dot(zoh_.current, z);
    state_.angle_rad += d_angle;
    energy_.electrical_j += v * dot(zoh_.charge, z);
    if (!balance_terms_) return;
    energy_.resistive_j += quadratic(zoh_.resistive, z);
    if (zoh_.has_friction) energy_.friction_j += quadratic(zoh_.friction, z);
    energy_.load_j += zoh_.load_torque_nm * d_angle;
  }

  MotorParameters<Scalar> parameters_{};
  int substeps_ = 10;
  Integrator integrator_ = Integrator::rk4;
  bool balance_terms_ = true;
  MotorState<Scalar> state_{};
  MotorEnergy<Scalar> energy_{};
  ZohCoefficients<Scalar> zoh_{};
  double zoh_period_s_ = 0.0;
};

}  // namespace dcservo
