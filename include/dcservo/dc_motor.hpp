// dcservo/dc_motor.hpp — the simulated DC motor (plant truth), docs/model.md §1.
//
//   L di/dt = v − R i − k_m ω                                  (Eq. 1)
//   J dω/dt = k_t i − b ω − τ_f − τ_load                        (Eq. 2 + friction, load)
//   dθ/dt  = ω
//
// Friction τ_f (MotorParameters::friction_model):
// - stick-slip (default): τ_f = τ_c sign(ω) while sliding; at ω = 0 the shaft
//   stays stuck (ω ≡ 0, τ_f balances the driving torque) while
//   |k_t i − τ_load| ≤ τ_s, and slides off in the direction of that torque
//   once it leaves ±τ_s. In each mode (slide+, slide−, stick) the plant is
//   linear, so it integrates exactly (hybrid_zoh.hpp, the mode interface).
// - smooth: τ_f = τ_c tanh(ω/ω_ε) (nonlinear: RK4 only).
//
// Inputs: armature voltage v [V], held constant over one controller period
// (zero-order hold), the period Ts [s]. Outputs: θ [rad], ω [rad/s], i [A],
// and energy accumulators integrated with the state:
//   electrical ∫v·i dt, resistive ∫R i² dt, friction ∫(bω² + τ_f ω) dt
//   (stick-slip: ∫τ_c|ω| dt; stuck: 0), load ∫τ_load ω dt  [J].
// Energy balance: electrical = resistive + friction + load + Δ(½Jω²) + Δ(½Li²)
// when k_t = k_m (two bodies: below).
//
// Integration (`Integrator`):
// - `rk4` (default): classical RK4 with `substeps` equal steps per period.
//   Precondition: r·h ≤ kMaxStableElectricalStep, h = Ts/substeps, with r the
//   stiffest rate (MotorParameters::stiffest_rate_per_s: R/L, b/J, and with
//   smooth friction τ_c/(ω_ε J)) (checked by `is_step_stable`; the scenario
//   loader refuses configurations that fail it). With stick-slip friction each
//   substep keeps the mode of its start (the stick test there), and a velocity
//   that changes sign within a substep ends it at 0: a cross-check of first
//   order at the events, exact in between to RK4's order.
// - `exact_zoh`: with no friction mode (τ_c = τ_s = 0) the plant is linear,
//   and for v and τ_load constant over the period the exact solution is
//     z = [ω, i, v, 1],  [ω, i](k+1) = Φ z(k),  θ(k+1) = θ(k) + g_θ·z(k),
//     Δq = g_q·z(k)  (charge ∫i dt),  electrical += v·Δq,  load += τ_load·(θ(k+1) − θ(k)),
//     resistive += zᵀ W_R z,  friction += zᵀ W_b z,
//   where [Φ; g_θ; g_q] are rows of e^{F Ts} for the augmented generator F
//   (θ and q appended as pure integrators) and W_R = R ∫₀^Ts e^{F₄ᵀt} e_i e_iᵀ e^{F₄t} dt,
//   W_b = b ∫ … e_ω e_ωᵀ … (Van Loan's block exponential; hybrid_zoh.hpp). All energy
//   accumulators are then exact too, and the balance holds to rounding. The
//   coefficients are computed in double (matrix_exponential.hpp) when the
//   parameters or Ts change (`prepare`, `set_parameters`, or the first `step`
//   with a new Ts), not per sample; those of the period before are kept beside
//   them, so steps that alternate two periods (a driver's delay splits each
//   sample in two, driver.hpp) compute each set once. No stability limit on Ts, and no overflow
//   for any R/L·Ts (the Gramians are doubled up from Ts/2^s when needed).
//   With stick-slip friction the same holds per mode: the full-sample
//   coefficients of slide+, slide− and stick are cached, a mode change inside
//   the sample (ω reaching 0; the driving torque leaving ±τ_s) is located on
//   the closed-form solution in double to kEventTolerance·Ts by a bracketed
//   root finder (the sample first split at the zeros of ω̇, so that a double
//   crossing is not missed), and each piece advances exactly by the closed
//   form of its own length (Gramians by exponentials of that length, with
//   EnergyTerms::all only); Coulomb work per sliding piece is
//   τ_c·|Δθ|. `last_events()` lists the mode changes of the last step.
//   Smooth friction with τ_c ≠ 0 (or coefficients that are not finite; the
//   loader refuses those) makes `exact_zoh` fall back to RK4 with `substeps`
//   and `uses_exact_zoh()` report false; then the RK4 precondition applies.
// Driver current limit (`set_current_limit`, I_max; inf = none, the default):
// the driver holds |i| ≤ I_max by lowering the voltage it applies. While held
// at i = σ I_max (σ = ±1) the terminal voltage is v_a = R σI_max + k_m ω
// (L di/dt = 0), the torque is constant and ω obeys J ω̇ = k_t σI_max − b ω −
// τ_f − τ_load (first order, closed form); the hold lasts while the command
// pushes outward, σ(v − σ R I_max − k_m ω) > 0, and |i| reaching I_max under v
// starts it. With `exact_zoh` these are two more events of the hybrid
// integrator (each located to kEventTolerance·Ts: |i| reaching I_max on the
// closed form split at the zeros of di/dt; the push changing sign, ω being
// monotone while held); electrical energy is ∫v_a i dt = R I_max² h + k_m σI_max Δθ
// over a held piece, so the balance holds with the limit too. A state above
// the limit at a step's start (an initial state, a lowered limit) is clamped
// to ±I_max. RK4 holds the current per substep (di/dt := 0 while held, i clamped
// to ±I_max after each substep): first order at the events. The linear plant
// with a limit takes the hybrid path (its friction modes with τ_c = 0).
// `last_step_current_limited()` and `last_terminal_voltage_v()` (the mean of
// v_a over the last step) report what the driver did.
// Compliant drive (`set_compliance`, drivetrain.hpp): with a finite gear
// stiffness the plant is the two-mass drive [ω_m, i, ω_l, δ] of drivetrain.hpp,
// linear, and integrates by its exact ZOH (the 8×8 exponential of its generator
// with θ_l and q appended, once per Ts or parameter change) whatever the
// integrator; the state's angle and velocity are the load's (θ_l, ω_l),
// `motor_velocity_rad_per_s()` and `twist_rad()` the rest. Electrical energy is
// v·Δq; with EnergyTerms::all each piece also adds R∫i², the dissipation
// ∫(b_m' ω_m² + b_l ω_l² + c(ω_m − ω_l)²) (friction_j) as quadratic forms of
// the 6-state z (Van Loan, `quadratic_integral`) and τ_load Δθ_l, so that
// electrical = resistive + friction + load + impact_loss_j + Δ(stored_energy_j)
// when k_t' = k_m' (η_g η_m = 1; otherwise the efficiencies' loss is not booked). Preconditions
// (the scenario loader checks them): no Coulomb or static friction, no current
// limit, J_m' > 0 and J_l = J_eq − J_m' > 0.
// Backlash (`set_compliance` with backlash_rad β > 0 and infinite stiffness):
// the rotor side and the load are two bodies while the gear output is inside
// the play (|δ| < β/2, δ = θ_m/N − θ_l; the two-mass generator with k = c = 0)
// and one rigid body in contact (δ = ±β/2, the reflected plant, ω_l = ω_m).
// In the play a sample is scanned at kBacklashScan points for a side being
// reached and the instant is bracketed on the exact solution (to
// kEventTolerance·Ts); the impact is plastic: both sides take the speed that
// keeps J_m' ω_m + J_l ω_l, and the kinetic energy lost, ½ μ (ω_m − ω_l)² with
// μ = J_m' J_l / J_eq, is booked in `impact_loss_j()`. Contact lasts while the
// rotor side pushes, σ τ_c ≥ 0 with τ_c = J_l ω̇ + b_l ω + τ_load the torque it
// passes on; its end is located on the rigid closed form split at the zeros of
// dτ_c/dt. The play starts centred (δ = 0) at `reset`. A side reached and left
// again between two scan points (a grazing inside Ts/16) is not seen. The
// same preconditions as the compliant drive apply.
// A parameter change (inertia, load) keeps θ, ω, i continuous in both modes.
// `EnergyTerms::electrical` integrates only the electrical energy (what the
// closed loop's figures use) and leaves resistive, friction and load at 0;
// θ, ω, i and the electrical energy are bit-identical to `EnergyTerms::all`.
// All member functions are noexcept and allocation-free.
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "dcservo/current_limit.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/hybrid_zoh.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/matrix_exponential.hpp"
#include "dcservo/motor_parameters.hpp"

namespace dcservo {

/// Largest (R/L)·h for which RK4 on the electrical pole is accepted. RK4's
/// real-axis stability limit is ≈ 2.785; 2.5 keeps a margin (docs/model.md §1).
inline constexpr double kMaxStableElectricalStep = 2.5;

/// The sides of the play meet (DcMotor with backlash): speeds before and after, kinetic energy lost.
struct BacklashImpact {
  double motor_velocity_before_rad_per_s = 0.0, load_velocity_before_rad_per_s = 0.0;
  double velocity_after_rad_per_s = 0.0, loss_j = 0.0;
};
/// A sample in the play is scanned at this many points for a side being reached (docs/model.md §1).
inline constexpr int kBacklashScan = 16;

/// How DcMotor::step integrates one period.
enum class Integrator { rk4, exact_zoh };
constexpr std::array<EnumText<Integrator>, 2> enum_table(EnumTag<Integrator>) noexcept {
  return {{{"rk4", Integrator::rk4}, {"exact-zoh", Integrator::exact_zoh}}};
}

/// The modes of the stick-slip plant (hybrid_zoh.hpp): sliding with ω > 0, with ω < 0, stuck at ω = 0.
enum class FrictionMode : unsigned char { slide_positive = 0, slide_negative = 1, stick = 2 };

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

/// The mode changes inside the last step: time from the step's start [s], the friction mode
/// entered and the current hold entered (0 free, ±1 held at ±I_max).
struct StepEvents {
  int count = 0;
  std::array<double, kMaxEventsPerSample> time_s{};
  std::array<FrictionMode, kMaxEventsPerSample> mode{};
  std::array<signed char, kMaxEventsPerSample> current_held{};
};

/// F₄ on z = [ω, i, v, 1] of the linear plant (no Coulomb torque).
template <typename Scalar>
[[nodiscard]] SquareMatrix<4> linear_generator(const MotorParameters<Scalar>& p) noexcept {
  const double r = double(p.resistance_ohm), l = double(p.inductance_h);
  const double kt = double(p.torque_constant_nm_per_a), km = double(p.backemf_constant_v_s_per_rad);
  const double j = double(p.inertia_kgm2), b = double(p.viscous_friction_nm_s_per_rad);
  const double load = double(p.load_torque_nm);
  SquareMatrix<4> f4{};
  f4[0] = {-b / j, kt / j, 0.0, -load / j};
  f4[1] = {-km / l, -r / l, 1.0 / l, 0.0};
  return f4;
}
/// F₄ of one stick-slip mode: the Coulomb torque ±τ_c in the constant column, or ω ≡ 0 while stuck.
template <typename Scalar>
[[nodiscard]] SquareMatrix<4> mode_generator(const MotorParameters<Scalar>& p, FrictionMode mode) noexcept {
  SquareMatrix<4> f4 = linear_generator(p);
  const double j = double(p.inertia_kgm2), load = double(p.load_torque_nm), tc = double(p.coulomb_friction_nm);
  if (mode == FrictionMode::slide_positive) f4[0][3] = -(load + tc) / j;
  if (mode == FrictionMode::slide_negative) f4[0][3] = -(load - tc) / j;
  if (mode == FrictionMode::stick) {
    f4[0] = {0.0, 0.0, 0.0, 0.0};  // ω ≡ 0: static friction balances the driving torque
    f4[1][0] = 0.0;
  }
  return f4;
}

/// Computes the exact ZOH coefficients of the linear plant; `ok = false` if it
/// has Coulomb or static friction (has_coulomb_friction) or they are not finite.
template <typename Scalar>
[[nodiscard]] ZohCoefficients<Scalar> exact_zoh_coefficients(const MotorParameters<Scalar>& p,
                                                             double period_s) noexcept {
  ZohCoefficients<Scalar> out;
  if (p.has_coulomb_friction() || !(period_s > 0.0) || !p.is_valid()) return out;
  out = mode_coefficients<Scalar>(linear_generator(p), double(p.resistance_ohm),
                                  double(p.viscous_friction_nm_s_per_rad), period_s, true);
  out.load_torque_nm = p.load_torque_nm;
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
  /// True when the plant is linear (no friction mode: τ_c = 0, and τ_s = 0 with stick-slip; valid set).
  [[nodiscard]] static bool is_linear(const MotorParameters<Scalar>& p) noexcept {
    return !p.has_coulomb_friction() && p.is_valid();
  }
  /// True when `exact_zoh` integrates these parameters exactly: linear, or
  /// linear in each mode (stick-slip friction); otherwise it falls back to RK4.
  [[nodiscard]] static bool is_piecewise_linear(const MotorParameters<Scalar>& p) noexcept {
    return (p.friction_model == FrictionModel::stick_slip || p.coulomb_friction_nm == Scalar(0)) && p.is_valid();
  }

  /// True when `exact_zoh` has finite coefficients for these parameters at period Ts.
  [[nodiscard]] static bool exact_coefficients_finite(const MotorParameters<Scalar>& p, double period_s) noexcept {
    DcMotor motor(p, 1, Integrator::exact_zoh);
    motor.prepare(period_s);
    return motor.uses_exact_zoh();
  }

  void reset(const MotorState<Scalar>& state = {}) noexcept {
    state_ = state;
    motor_velocity_ = state.velocity_rad_per_s;
    twist_ = Scalar(0);  // a compliant shaft untwisted; backlash: in the middle of the play
    contact_ = 0;
    impact_loss_j_ = 0.0;
    impacts_ = 0;
    last_impact_ = {};
    energy_ = {};
    events_.count = 0;
    limited_last_ = false;
  }
  /// Change parameters from now on; the state stays continuous. With
  /// `exact_zoh` the coefficients are recomputed here once Ts is known.
  void set_parameters(const MotorParameters<Scalar>& parameters) noexcept {
    assert(check(parameters).ok());
    parameters_ = parameters;
    zoh_.ok = false;
    hybrid_ok_ = false;
    two_mass_ok_ = false;
    other_period_.valid = false;
    if (integrator_ == Integrator::exact_zoh && zoh_period_s_ > 0.0) prepare(zoh_period_s_);
  }
  /// A compliant (two-mass) drive from now on; an inactive one (infinite stiffness) makes the plant rigid again.
  void set_compliance(const Compliance<Scalar>& compliance) noexcept {
    compliance_ = compliance;
    two_mass_ok_ = false;
    other_period_.valid = false;
    zoh_.ok = false;
    hybrid_ok_ = false;
    if (integrator_ == Integrator::exact_zoh && zoh_period_s_ > 0.0) prepare(zoh_period_s_);
  }
  [[nodiscard]] const Compliance<Scalar>& compliance() const noexcept { return compliance_; }
  /// Sets the compliant drive's own states (after `reset`): rotor speed on the output scale, twist δ.
  void set_two_mass_state(Scalar motor_velocity_rad_per_s, Scalar twist_rad) noexcept {
    motor_velocity_ = motor_velocity_rad_per_s;
    twist_ = twist_rad;
  }
  /// ω_m: the rotor's speed on the output scale (= ω_l when rigid).
  [[nodiscard]] Scalar motor_velocity_rad_per_s() const noexcept {
    return two_bodies() ? motor_velocity_ : state_.velocity_rad_per_s;
  }
  /// δ = θ_m/N − θ_l: the twist of a compliant drive (0 when rigid).
  [[nodiscard]] Scalar twist_rad() const noexcept { return two_bodies() ? twist_ : Scalar(0); }
  /// What an encoder on the rotor reads, on the output scale: θ_m/N = θ_l + δ and ω_m (the state when rigid).
  [[nodiscard]] MotorState<Scalar> motor_side_state() const noexcept {
    if (!two_bodies()) return state_;
    return {state_.angle_rad + twist_, motor_velocity_, state_.current_a};
  }
  /// The state an encoder mounted on the rotor (`motor_side`) or on the output shaft sees.
  [[nodiscard]] MotorState<Scalar> sensed_state(bool motor_side) const noexcept {
    return motor_side ? motor_side_state() : state_;
  }
  /// True when the drive is two bodies: a finite stiffness or play (drivetrain.hpp).
  [[nodiscard]] bool two_bodies() const noexcept { return compliance_.active() || compliance_.has_play(); }
  /// Backlash: the side in contact (+1, −1) or 0 in the play; the impacts so far and their loss [J].
  [[nodiscard]] int contact_side() const noexcept { return contact_; }
  [[nodiscard]] std::uint64_t impacts() const noexcept { return impacts_; }
  [[nodiscard]] double impact_loss_j() const noexcept { return impact_loss_j_; }
  [[nodiscard]] const BacklashImpact& last_impact() const noexcept { return last_impact_; }

  /// The driver's current limit I_max [A] from now on (inf: none; header comment).
  /// Precondition: I_max > 0 (or inf).
  void set_current_limit(Scalar limit_a) noexcept {
    current_limit_a_ = limit_a;
    has_current_limit_ = std::isfinite(double(limit_a));
    limited_last_ = false;
    zoh_.ok = false;
    hybrid_ok_ = false;
    other_period_.valid = false;
    if (integrator_ == Integrator::exact_zoh && zoh_period_s_ > 0.0) prepare(zoh_period_s_);
  }
  [[nodiscard]] Scalar current_limit_a() const noexcept { return current_limit_a_; }
  /// True when the driver held the current at ±I_max during part of the last step.
  [[nodiscard]] bool last_step_current_limited() const noexcept { return limited_last_; }
  /// With a current limit: the mean over the last step of the voltage the driver applied (v unless
  /// the current was held). Without one it is not kept (the caller's v is the answer).
  [[nodiscard]] Scalar last_terminal_voltage_v() const noexcept { return terminal_mean_v_; }

  /// Precomputes the `exact_zoh` coefficients for period Ts (otherwise done
  /// by the first `step` with that Ts): the linear plant's, or each friction
  /// mode's. No effect with `rk4`.
  void prepare(double period_s) noexcept {
    if (integrator_ != Integrator::exact_zoh) return;
    zoh_period_s_ = period_s;
    if (two_bodies()) {
      zoh_ = {};
      hybrid_ok_ = false;
      prepare_two_mass(period_s);
      return;
    }
    zoh_ = has_current_limit_ ? ZohCoefficients<Scalar>{} : exact_zoh_coefficients(parameters_, period_s);
    hybrid_ok_ = false;
    if (zoh_.ok || !is_piecewise_linear(parameters_) || !(period_s > 0.0)) return;
    bool ok = true;
    for (std::size_t m = 0; m < 3; ++m) {
      generators_[m] = mode_generator(parameters_, FrictionMode(m));
      modes_[m] = mode_coefficients<Scalar>(generators_[m], double(parameters_.resistance_ohm),
                                            double(parameters_.viscous_friction_nm_s_per_rad), period_s,
                                            balance_terms_);
      ok = ok && modes_[m].ok;
    }
    const double half = 0.5 * (generators_[0][0][0] - generators_[0][1][1]);
    real_poles_ = half * half + generators_[0][0][1] * generators_[0][1][0] > 0.0;
    hybrid_ok_ = ok;
  }

  /// Integrate one period Ts with v held constant.
  DCSERVO_ALWAYS_INLINE void step(Scalar voltage_v, Scalar period_s) noexcept {
    if (integrator_ == Integrator::exact_zoh && double(period_s) == zoh_period_s_) [[likely]] {
      if (zoh_.ok) [[likely]] {
        zoh_step(voltage_v);
        return;
      }
      if (hybrid_ok_) {
        if (!slide_sample(voltage_v)) hybrid_step(voltage_v);
        return;
      }
    }
    step_slow(voltage_v, period_s);
  }

 private:
  /// `step` other than exact ZOH at the prepared period: a new period, or RK4.
  DCSERVO_NOINLINE void step_slow(Scalar voltage_v, Scalar period_s) noexcept {
    if (integrator_ == Integrator::exact_zoh && double(period_s) != zoh_period_s_ && zoh_period_s_ > 0.0) {
      // A new period: the other period's coefficients when they are this one's, else computed; the
      // current ones are kept as the other's either way.
      const bool known = other_period_.valid && other_period_.zoh_period_s == double(period_s);
      swap_other_period();
      other_period_.valid = true;
      if (!known) prepare(double(period_s));
    }
    if (two_bodies()) {
      if (!two_mass_ok_ || double(period_s) != two_mass_period_s_) prepare_two_mass(double(period_s));
      two_mass_step(voltage_v);
      return;
    }
    if (integrator_ == Integrator::exact_zoh) {
      if (double(period_s) != zoh_period_s_) prepare(double(period_s));
      if (zoh_.ok) {
        zoh_step(voltage_v);
        return;
      }
      if (hybrid_ok_) {
        if (!slide_sample(voltage_v)) hybrid_step(voltage_v);
        return;
      }
    }
    events_.count = 0;
    const Scalar h = period_s / Scalar(substeps_);
    if (has_current_limit_) {
      rk4_current_limited(voltage_v, h, period_s);
      return;
    }
    // With τ_c = 0 the friction term is skipped: τ_c·tanh(·) would add ±0, so the
    // result is bit-identical, only cheaper.
    const bool smooth = parameters_.friction_model == FrictionModel::smooth;
    const bool coulomb = parameters_.has_coulomb_friction();
    if (coulomb && !smooth) {
      if (balance_terms_) for (int s = 0; s < substeps_; ++s) rk4_stick_slip<true>(voltage_v, h);
      else for (int s = 0; s < substeps_; ++s) rk4_stick_slip<false>(voltage_v, h);
    }
    else if (coulomb && balance_terms_) for (int s = 0; s < substeps_; ++s) rk4<true, true>(voltage_v, h);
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
  /// True when the last `prepare` gave exact coefficients (integrator
  /// `exact_zoh`, a piecewise-linear plant); false means steps use RK4.
  [[nodiscard]] bool uses_exact_zoh() const noexcept {
    return integrator_ == Integrator::exact_zoh && (zoh_.ok || hybrid_ok_ || two_mass_ok_);
  }
  [[nodiscard]] const ZohCoefficients<Scalar>& zoh_coefficients() const noexcept { return zoh_; }
  /// The mode changes located inside the last step (exact ZOH with stick-slip friction).
  [[nodiscard]] const StepEvents& last_events() const noexcept { return events_; }
  /// The mode the current state starts the next step in (the entry rule of docs/model.md §1).
  [[nodiscard]] FrictionMode mode() const noexcept { return entry_mode(); }

  /// ½Jω² + ½Li² [J]; two bodies: ½J_m'ω_m² + ½J_lω_l² + ½kδ² + ½Li².
  [[nodiscard]] Scalar stored_energy_j() const noexcept {
    if (two_bodies()) {
      const Scalar jm = compliance_.motor_side_inertia_kgm2, jl = parameters_.inertia_kgm2 - jm;
      const Scalar spring = compliance_.active() ? compliance_.stiffness_nm_per_rad * twist_ * twist_ : Scalar(0);
      return Scalar(0.5) * (jm * motor_velocity_ * motor_velocity_ +
                            jl * state_.velocity_rad_per_s * state_.velocity_rad_per_s + spring +
                            parameters_.inductance_h * state_.current_a * state_.current_a);
    }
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
  /// One classical RK4 step of (ω, i) under f from the current state over h: every member's
  /// increment h/6 (k₁ + 2(k₂ + k₃) + k₄), the energy integrands included (the three RK4 paths).
  template <typename F>
  DCSERVO_ALWAYS_INLINE Derivative rk4_increment(const F& f, Scalar h) const noexcept {
    const Scalar w0 = state_.velocity_rad_per_s, i0 = state_.current_a;
    const Scalar half = Scalar(0.5) * h;
    const Derivative k1 = f(w0, i0);
    const Derivative k2 = f(w0 + half * k1.d_velocity, i0 + half * k1.d_current);
    const Derivative k3 = f(w0 + half * k2.d_velocity, i0 + half * k2.d_current);
    const Derivative k4 = f(w0 + h * k3.d_velocity, i0 + h * k3.d_current);
    const Scalar sixth = h / Scalar(6);
    auto comb = [&](auto member) {
      return sixth * (k1.*member + Scalar(2) * (k2.*member + k3.*member) + k4.*member);
    };
    return {comb(&Derivative::d_angle), comb(&Derivative::d_velocity), comb(&Derivative::d_current),
            comb(&Derivative::d_el),    comb(&Derivative::d_res),      comb(&Derivative::d_fric),
            comb(&Derivative::d_load)};
  }
  /// Adds an RK4 increment to θ, i and the electrical energy (and the balance terms when kept);
  /// ω is the caller's, which may clamp it.
  template <bool kBalance>
  DCSERVO_ALWAYS_INLINE void add_increment(const Derivative& d) noexcept {
    state_.angle_rad += d.d_angle;
    state_.current_a += d.d_current;
    energy_.electrical_j += d.d_el;
    if constexpr (kBalance) {
      energy_.resistive_j += d.d_res;
      energy_.friction_j += d.d_fric;
      energy_.load_j += d.d_load;
    }
  }
  template <bool kCoulomb, bool kBalance>
  void rk4(Scalar v, Scalar h) noexcept {
    const Derivative d = rk4_increment([&](Scalar omega, Scalar i) { return derivative<kCoulomb>(v, omega, i); }, h);
    state_.velocity_rad_per_s += d.d_velocity;
    add_increment<kBalance>(d);
  }
  /// RK4 substep of the stick-slip plant in the mode of the substep's start (sign s of the
  /// Coulomb torque, or stuck); a sign change of ω within the substep ends it at ω = 0.
  template <bool kBalance>
  void rk4_stick_slip(Scalar v, Scalar h) noexcept {
    const auto& p = parameters_;
    const FrictionMode mode = entry_mode();
    const Scalar sign = mode == FrictionMode::slide_positive ? Scalar(1)
                        : mode == FrictionMode::slide_negative ? Scalar(-1) : Scalar(0);
    const bool stuck = mode == FrictionMode::stick;
    auto f = [&](Scalar omega, Scalar i) noexcept {
      const Scalar friction_torque = p.viscous_friction_nm_s_per_rad * omega + p.coulomb_friction_nm * sign;
      Derivative d;
      d.d_angle = omega;
      d.d_velocity = stuck ? Scalar(0)
                           : (p.torque_constant_nm_per_a * i - friction_torque - p.load_torque_nm) / p.inertia_kgm2;
      d.d_current = (v - p.resistance_ohm * i - p.backemf_constant_v_s_per_rad * omega) / p.inductance_h;
      d.d_el = v * i;
      d.d_res = p.resistance_ohm * i * i;
      d.d_fric = friction_torque * omega;
      d.d_load = p.load_torque_nm * omega;
      return d;
    };
    const Derivative d = rk4_increment(f, h);
    state_.velocity_rad_per_s += d.d_velocity;
    if (sign * state_.velocity_rad_per_s < Scalar(0)) state_.velocity_rad_per_s = Scalar(0);
    add_increment<kBalance>(d);
  }

  DCSERVO_ALWAYS_INLINE static Scalar dot(const typename ZohCoefficients<Scalar>::Row& row, const std::array<Scalar, 4>& z) noexcept {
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

  // ------------------------------------------------------------ stick-slip (hybrid_zoh.hpp)

  /// The driving torque k_t i − τ_load [N·m], in double.
  [[nodiscard]] double driving_torque(double current_a) const noexcept {
    return double(parameters_.torque_constant_nm_per_a) * current_a - double(parameters_.load_torque_nm);
  }
  /// Entry rule: sliding with the sign of ω; at ω = 0 stuck while |k_t i − τ_load| ≤ τ_s, else
  /// sliding in the direction of the driving torque.
  [[nodiscard]] FrictionMode entry_mode() const noexcept {
    const Scalar w = state_.velocity_rad_per_s;
    if (w > Scalar(0)) return FrictionMode::slide_positive;
    if (w < Scalar(0)) return FrictionMode::slide_negative;
    const double d = driving_torque(double(state_.current_a));
    const double ts = double(parameters_.static_friction_or_coulomb_nm());
    if (std::abs(d) <= ts) return FrictionMode::stick;
    return d > 0.0 ? FrictionMode::slide_positive : FrictionMode::slide_negative;
  }
  /// The successor of a slide at ω = 0 with driving torque d: stuck while |d| ≤ τ_s, or the
  /// opposite slide (a slide that reaches 0 has d ≤ τ_c ≤ τ_s in its own direction).
  [[nodiscard]] FrictionMode after_slide(FrictionMode mode, double current_a) const noexcept {
    const double d = driving_torque(current_a);
    const double s = mode == FrictionMode::slide_positive ? 1.0 : -1.0;
    if (s * d < -double(parameters_.static_friction_or_coulomb_nm()))
      return mode == FrictionMode::slide_positive ? FrictionMode::slide_negative : FrictionMode::slide_positive;
    return FrictionMode::stick;
  }

  /// True when a slide surely keeps s·ω > 0 over a full sample from (ω₀, i₀) to the end (ω₁, i₁) of
  /// the cached rows, tested without exponentials (real poles only). With real poles ω̇ and ω̈ are
  /// sums of two exponentials, each with at most one zero, so s·ω has a minimum inside only if s·ω̇
  /// goes from < 0 to > 0; then, if s·ω̈(0) > 0, s·ω̇ rises up to the minimum t_m and
  ///   s·ω(t_m) ≥ s·(ω₀ + ω̇₀ t_m) ≥ s·(ω₀ + ω̇₀ Ts),
  /// and if also s·ω̈(Ts) > 0, s·ω is convex and lies above both end tangents, whose crossing
  /// bounds it more tightly. A bound > 0 excludes the zero; otherwise the closed form decides.
  [[nodiscard]] DCSERVO_ALWAYS_INLINE bool slide_stays(FrictionMode mode, double w0, double i0, double v, double w1, double i1) const noexcept {
    const double s = mode == FrictionMode::slide_positive ? 1.0 : -1.0;
    if (!(s * w1 > 0.0)) return false;
    const SquareMatrix<4>& f = generators_[std::size_t(mode)];
    const double rate0 = f[0][0] * w0 + f[0][1] * i0 + f[0][2] * v + f[0][3];
    const double rate1 = f[0][0] * w1 + f[0][1] * i1 + f[0][2] * v + f[0][3];
    if (!(s * rate0 < 0.0 && s * rate1 > 0.0)) return true;
    const double accel0 = f[0][0] * rate0 + f[0][1] * (f[1][0] * w0 + f[1][1] * i0 + f[1][2] * v + f[1][3]);
    if (!(s * accel0 > 0.0)) return false;
    const double h = zoh_period_s_;
    double bound = s * (w0 + rate0 * h);
    const double accel1 = f[0][0] * rate1 + f[0][1] * (f[1][0] * w1 + f[1][1] * i1 + f[1][2] * v + f[1][3]);
    if (s * accel1 > 0.0) {
      const double t = (w1 - w0 - rate1 * h) / (rate0 - rate1);  // s(ω₀ + ω̇₀ t) = s(ω₁ + ω̇₁ (t − Ts))
      if (t > 0.0 && t < h) bound = std::max(bound, s * (w0 + rate0 * t));
    }
    return bound > 0.0;
  }

  /// The first event of `mode` in (0, h] from the current state, or −1: time and successor.
  double locate_event(FrictionMode mode, double v, double h, bool full, FrictionMode& next) const noexcept {
    const double w0 = double(state_.velocity_rad_per_s), i0 = double(state_.current_a);
    const double tol = kEventTolerance * zoh_period_s_;
    const SquareMatrix<4>& f4 = generators_[std::size_t(mode)];
    if (mode == FrictionMode::stick) {
      // i(t) = i∞ + (i₀ − i∞) e^{−(R/L)t}: the driving torque is monotone over the piece. Over the
      // full sample the cached rows give i(Ts) without an exponential.
      const double rate = -f4[1][1], i_inf = f4[1][2] * v / rate;
      auto current = [&](double t) { return i_inf + (i0 - i_inf) * std::exp(-rate * t); };
      const std::array<Scalar, 4> z{Scalar(0), state_.current_a, Scalar(v), Scalar(1)};
      const double i_end = full ? double(dot(modes_[std::size_t(mode)].current, z)) : current(h);
      const double d_end = driving_torque(i_end);
      const double static_nm = double(parameters_.static_friction_or_coulomb_nm());
      if (!(std::abs(d_end) > static_nm)) return -1.0;
      const double sigma = d_end > 0.0 ? 1.0 : -1.0;
      auto value = [&](double t) { return sigma * driving_torque(current(t)) - static_nm; };
      auto escaped = [](double, double g) { return g > 0.0; };
      next = sigma > 0.0 ? FrictionMode::slide_positive : FrictionMode::slide_negative;
      // The breakaway in closed form: i(t_b) = i* with k_t i* − τ_load = σ τ_s, so
      // t_b = ln((i₀ − i∞)/(i* − i∞))/(R/L) (a ratio ≥ 1 by rounding: at once). Rounding can leave
      // g(t_b) ≤ 0, so it steps on by tol/4; the instant is kept only where [t_b − tol, t_b] brackets
      // the escape, else (a slow drift through i*, where the logarithm loses digits) the bracketed
      // search decides. The end test above used the cached rows: if the closed form says the shaft
      // is still held at h, it is (no event), as `value` sees it.
      const double i_star = (sigma * static_nm + double(parameters_.load_torque_nm)) /
                            double(parameters_.torque_constant_nm_per_a);
      const double ratio = (i_star - i_inf) / (i0 - i_inf);
      double t = ratio >= 1.0 ? 0.0 : ratio > 0.0 ? std::min(h, -std::log(ratio) / rate) : h;
      for (int k = 0; k < 8 && !(value(t) > 0.0) && t < h; ++k) t = std::min(h, t + 0.25 * tol);
      const bool bracketed = value(t) > 0.0 && (t == 0.0 || !(value(std::max(0.0, t - tol)) > 0.0));
      if (bracketed) return t;
      return value(h) > 0.0 ? bracketed_event(value, escaped, 0.0, h, tol) : -1.0;
    }
    const double s = mode == FrictionMode::slide_positive ? 1.0 : -1.0;
    if (full && real_poles_) {
      // Cheap exclusion on the cached full-sample rows (slide_stays).
      const ZohCoefficients<Scalar>& c = modes_[std::size_t(mode)];
      const std::array<Scalar, 4> z{state_.velocity_rad_per_s, state_.current_a, Scalar(v), Scalar(1)};
      if (slide_stays(mode, w0, i0, v, double(dot(c.velocity, z)), double(dot(c.current, z)))) return -1.0;
    }
    const AffineFlow2 flow(f4, w0, i0, v);
    std::array<double, 8> extrema{};
    const int n = flow.extrema(h, extrema);
    double a = 0.0, wa = s * w0;
    for (int k = 0; k <= n; ++k) {
      const double b = k < n ? extrema[std::size_t(k)] : h;
      const double wb = s * flow.velocity(b);
      if (wa > 0.0 && !(wb > 0.0)) {
        // g = −s ω, g' = −s ω̇, g'' = −s ω̈: s ω is monotone on [a, b], so Halley's steps on the
        // closed form are safe.
        auto eval = [&](double t, double& g, double& slope, double& curvature) {
          double w = 0.0, rate = 0.0, acceleration = 0.0;
          flow.velocity_rate_acceleration(t, w, rate, acceleration);
          g = -s * w;
          slope = -s * rate;
          curvature = -s * acceleration;
        };
        const double t = halley_event(eval, a, b, -wa, -wb, tol);
        next = after_slide(mode, flow.current(t));
        return t;
      }
      a = b;
      wa = wb;
    }
    return -1.0;
  }

  /// Advances the state by one piece of length h in `mode` with coefficients c.
  void advance(FrictionMode mode, Scalar v, const ZohCoefficients<Scalar>& c) noexcept {
    const std::array<Scalar, 4> z{state_.velocity_rad_per_s, state_.current_a, v, Scalar(1)};
    if (mode == FrictionMode::stick) {
      state_.velocity_rad_per_s = Scalar(0);
      state_.current_a = dot(c.current, z);
      energy_.electrical_j += v * dot(c.charge, z);
      if (balance_terms_) energy_.resistive_j += quadratic(c.resistive, z);
      return;
    }
    const Scalar s = mode == FrictionMode::slide_positive ? Scalar(1) : Scalar(-1);
    const Scalar d_angle = dot(c.angle, z);
    state_.velocity_rad_per_s = dot(c.velocity, z);
    if (s * state_.velocity_rad_per_s < Scalar(0)) state_.velocity_rad_per_s = Scalar(0);  // rounding only
    state_.current_a = dot(c.current, z);
    state_.angle_rad += d_angle;
    energy_.electrical_j += v * dot(c.charge, z);
    if (!balance_terms_) return;
    energy_.resistive_j += quadratic(c.resistive, z);
    if (c.has_friction) energy_.friction_j += quadratic(c.friction, z);
    energy_.friction_j += parameters_.coulomb_friction_nm * s * d_angle;
    energy_.load_j += parameters_.load_torque_nm * d_angle;
  }
  /// Advances the state by a piece of length h < Ts (before or after an event) in `mode`: state,
  /// Δθ and Δq from the closed form (scalar exponentials only), the Gramians (EnergyTerms::all
  /// only) from the exponentials of this length.
  void advance_partial(FrictionMode mode, Scalar v, double h) noexcept {
    const SquareMatrix<4>& f4 = generators_[std::size_t(mode)];
    const std::array<Scalar, 4> z{state_.velocity_rad_per_s, state_.current_a, v, Scalar(1)};
    const double w0 = double(z[0]), i0 = double(z[1]);
    double w1 = 0.0, i1 = 0.0, d_angle = 0.0, d_charge = 0.0;
    if (mode == FrictionMode::stick) {
      const double rate = -f4[1][1], i_inf = f4[1][2] * double(v) / rate, decay = std::expm1(-rate * h);
      i1 = i0 + (i0 - i_inf) * decay;
      d_charge = i_inf * h - (i0 - i_inf) * decay / rate;
    } else {
      AffineFlow2(f4, w0, i0, double(v)).at(h, w1, i1, d_angle, d_charge);
    }
    if (balance_terms_) {
      const ZohCoefficients<Scalar> c = mode_coefficients<Scalar>(f4, double(parameters_.resistance_ohm),
                                                                  double(parameters_.viscous_friction_nm_s_per_rad), h, true);
      if (c.ok) {
        energy_.resistive_j += quadratic(c.resistive, z);
        if (c.has_friction && mode != FrictionMode::stick) energy_.friction_j += quadratic(c.friction, z);
      }
    }
    energy_.electrical_j += v * Scalar(d_charge);
    state_.current_a = Scalar(i1);
    if (mode == FrictionMode::stick) {
      state_.velocity_rad_per_s = Scalar(0);
      return;
    }
    const Scalar s = mode == FrictionMode::slide_positive ? Scalar(1) : Scalar(-1);
    state_.velocity_rad_per_s = Scalar(w1);
    if (s * state_.velocity_rad_per_s < Scalar(0)) state_.velocity_rad_per_s = Scalar(0);  // rounding only
    state_.angle_rad += Scalar(d_angle);
    if (!balance_terms_) return;
    energy_.friction_j += parameters_.coulomb_friction_nm * s * Scalar(d_angle);
    energy_.load_j += parameters_.load_torque_nm * Scalar(d_angle);
  }

  /// The common stick-slip sample, inline in `step`: sliding throughout (ω ≠ 0, real poles, no
  /// current limit) and cleared by slide_stays, so the cached full-sample rows are the answer.
  /// False when the sample needs hybrid_step's events (the state is then unchanged).
  DCSERVO_ALWAYS_INLINE bool slide_sample(Scalar v) noexcept {
    const Scalar w0 = state_.velocity_rad_per_s;
    if (has_current_limit_ || !real_poles_ || w0 == Scalar(0)) return false;
    const FrictionMode mode = w0 > Scalar(0) ? FrictionMode::slide_positive : FrictionMode::slide_negative;
    const ZohCoefficients<Scalar>& c = modes_[std::size_t(mode)];
    const std::array<Scalar, 4> z{w0, state_.current_a, v, Scalar(1)};
    const Scalar w1 = dot(c.velocity, z);
    const Scalar i1 = dot(c.current, z);
    if (!slide_stays(mode, double(z[0]), double(z[1]), double(v), double(w1), double(i1))) return false;
    events_.count = 0;
    const Scalar d_angle = dot(c.angle, z);
    state_.velocity_rad_per_s = w1;
    state_.current_a = i1;
    state_.angle_rad += d_angle;
    energy_.electrical_j += v * dot(c.charge, z);
    if (!balance_terms_) return true;
    const Scalar s = mode == FrictionMode::slide_positive ? Scalar(1) : Scalar(-1);
    energy_.resistive_j += quadratic(c.resistive, z);
    if (c.has_friction) energy_.friction_j += quadratic(c.friction, z);
    energy_.friction_j += parameters_.coulomb_friction_nm * s * d_angle;
    energy_.load_j += parameters_.load_torque_nm * d_angle;
    return true;
  }

  /// One stick-slip sample with its events (hybrid_zoh.hpp), after slide_sample declined it; the
  /// current-limited one branches off.
  DCSERVO_NOINLINE void hybrid_step(Scalar v) noexcept {
    if (has_current_limit_) {
      hybrid_step_limited(v);
      return;
    }
    events_.count = 0;
    FrictionMode mode = entry_mode();
    double left = zoh_period_s_, elapsed = 0.0;
    for (int e = 0;; ++e) {
      FrictionMode next = mode;
      const bool full = e == 0;
      const double t = e < kMaxEventsPerSample ? locate_event(mode, double(v), left, full, next) : -1.0;
      if (t < 0.0) {
        if (full) advance(mode, v, modes_[std::size_t(mode)]);
        else advance_partial(mode, v, left);
        return;
      }
      if (t > 0.0) advance_partial(mode, v, t);
      if (mode != FrictionMode::stick) state_.velocity_rad_per_s = Scalar(0);
      elapsed += t;
      events_.time_s[std::size_t(events_.count)] = elapsed;
      events_.mode[std::size_t(events_.count)] = next;
      ++events_.count;
      mode = next;
      left = zoh_period_s_ - elapsed;
      if (!(left > 0.0)) return;
    }
  }

  // ------------------------------------------------------------ two bodies (drivetrain.hpp)

  /// Rows of e^{F₈ h} for z = [ω_m, i, ω_l, δ, v, 1] with θ_l and q appended: ω_m⁺, i⁺, ω_l⁺, δ⁺, Δθ_l, Δq;
  /// with `gramians` also W_R (R ∫i²) and W_d (∫ b_m' ω_m² + b_l ω_l² + c (ω_m − ω_l)²) as zᵀ W z.
  struct BodyRows {
    using Matrix6 = std::array<std::array<Scalar, 6>, 6>;
    Matrix6 row{}, resistive{}, dissipation{};
    bool ok = false, gramians = false;
  };
  [[nodiscard]] BodyRows body_rows(const SquareMatrix<6>& f6, double h, bool gramians) const noexcept {
    SquareMatrix<8> f8{};
    for (std::size_t n = 0; n < 6; ++n)
      for (std::size_t m = 0; m < 6; ++m) f8[n][m] = f6[n][m] * h;
    f8[6][2] = h;  // θ_l' = ω_l
    f8[7][1] = h;  // q' = i
    const auto e8 = matrix_exponential(f8);
    BodyRows out;
    out.ok = e8.ok;
    for (std::size_t m = 0; m < 6; ++m) {
      for (std::size_t n = 0; n < 4; ++n) out.row[n][m] = Scalar(e8.value[n][m]);
      out.row[4][m] = Scalar(e8.value[6][m]);
      out.row[5][m] = Scalar(e8.value[7][m]);
    }
    if (!gramians || !out.ok) return out;
    const double bm = double(compliance_.motor_side_viscous_nm_s_per_rad);
    const double bl = double(parameters_.viscous_friction_nm_s_per_rad) - bm;
    const double c = compliance_.active() ? double(compliance_.damping_nm_s_per_rad) : 0.0;
    SquareMatrix<6> qr{}, qd{}, wr{}, wd{};
    qr[1][1] = double(parameters_.resistance_ohm);
    qd[0][0] = bm + c;
    qd[2][2] = bl + c;
    qd[0][2] = qd[2][0] = -c;
    out.ok = quadratic_integral(f6, qr, h, wr) && quadratic_integral(f6, qd, h, wd);
    for (std::size_t n = 0; n < 6; ++n)
      for (std::size_t m = 0; m < 6; ++m) {
        out.resistive[n][m] = Scalar(wr[n][m]);
        out.dissipation[n][m] = Scalar(wd[n][m]);
      }
    out.gramians = true;
    return out;
  }
  [[nodiscard]] std::array<Scalar, 6> body_state(Scalar v) const noexcept {
    return {motor_velocity_, state_.current_a, state_.velocity_rad_per_s, twist_, v, Scalar(1)};
  }
  [[nodiscard]] static Scalar body_row(const BodyRows& r, std::size_t n, const std::array<Scalar, 6>& z) noexcept {
    Scalar sum = Scalar(0);
    for (std::size_t m = 0; m < 6; ++m) sum += r.row[n][m] * z[m];
    return sum;
  }
  [[nodiscard]] static Scalar body_quadratic(const typename BodyRows::Matrix6& w, const std::array<Scalar, 6>& z) noexcept {
    Scalar sum = Scalar(0);
    for (std::size_t n = 0; n < 6; ++n)
      for (std::size_t m = 0; m < 6; ++m) sum += z[n] * w[n][m] * z[m];
    return sum;
  }
  /// Advances the two-body state by the rows of one piece (and its energy terms when it has them).
  void apply_body_rows(const BodyRows& r, Scalar v) noexcept {
    const std::array<Scalar, 6> z = body_state(v);
    motor_velocity_ = body_row(r, 0, z);
    state_.current_a = body_row(r, 1, z);
    state_.velocity_rad_per_s = body_row(r, 2, z);
    twist_ = body_row(r, 3, z);
    const Scalar d_angle = body_row(r, 4, z);
    state_.angle_rad += d_angle;
    energy_.electrical_j += v * body_row(r, 5, z);
    if (!r.gramians) return;
    energy_.resistive_j += body_quadratic(r.resistive, z);
    energy_.friction_j += body_quadratic(r.dissipation, z);
    energy_.load_j += parameters_.load_torque_nm * d_angle;
  }
  /// δ (or the position in the play) after h from the current state, in double.
  [[nodiscard]] double twist_after(const SquareMatrix<6>& f6, double h, Scalar v) const noexcept {
    const BodyRows r = body_rows(f6, h, false);
    const std::array<Scalar, 6> z = body_state(v);
    double sum = 0.0;
    for (std::size_t m = 0; m < 6; ++m) sum += double(r.row[3][m]) * double(z[m]);
    return sum;
  }

  void prepare_two_mass(double period_s) noexcept {
    two_mass_period_s_ = period_s;
    if (compliance_.active()) {
      two_mass_rows_ = body_rows(two_mass_generator(parameters_, compliance_), period_s, balance_terms_);
      two_mass_ok_ = two_mass_rows_.ok;
      return;
    }
    // Backlash: in the play the two sides are free (the two-mass generator with k = c = 0); in
    // contact they turn as the rigid reflected plant, ω_l's row a copy of ω_m's, δ constant.
    Compliance<Scalar> free_sides = compliance_;
    free_sides.stiffness_nm_per_rad = Scalar(0);
    free_sides.damping_nm_s_per_rad = Scalar(0);
    gap_generator_ = two_mass_generator(parameters_, free_sides);
    const SquareMatrix<4> rigid = linear_generator(parameters_);
    contact_generator_ = {};
    contact_generator_[0] = {rigid[0][0], rigid[0][1], 0.0, 0.0, rigid[0][2], rigid[0][3]};
    contact_generator_[1] = {rigid[1][0], rigid[1][1], 0.0, 0.0, rigid[1][2], rigid[1][3]};
    contact_generator_[2] = contact_generator_[0];
    gap_rows_ = body_rows(gap_generator_, period_s, balance_terms_);
    gap_scan_rows_ = body_rows(gap_generator_, period_s / kBacklashScan, balance_terms_);
    contact_rows_ = body_rows(contact_generator_, period_s, balance_terms_);
    two_mass_ok_ = gap_rows_.ok && gap_scan_rows_.ok && contact_rows_.ok;
  }
  void two_mass_step(Scalar v) noexcept {
    events_.count = 0;
    if (compliance_.active()) {
      apply_body_rows(two_mass_rows_, v);
      return;
    }
    backlash_step(v);
  }

  // ------------------------------------------------------------ backlash (docs/model.md §1)

  /// τ_c: the torque the rotor side passes to the load in contact, from the rigid motion's ω̇:
  /// τ_c = J_l ω̇ + b_l ω + τ_load, ω̇ = (k_t' i − b_eq ω − τ_load)/J_eq; as c_ω ω + c_i i + c_0.
  void contact_torque_coefficients(double& cw, double& ci, double& c0) const noexcept {
    const auto& p = parameters_;
    const double jeq = double(p.inertia_kgm2), jl = jeq - double(compliance_.motor_side_inertia_kgm2);
    const double bl = double(p.viscous_friction_nm_s_per_rad) - double(compliance_.motor_side_viscous_nm_s_per_rad);
    const double load = double(p.load_torque_nm);
    cw = bl - jl * double(p.viscous_friction_nm_s_per_rad) / jeq;
    ci = jl * double(p.torque_constant_nm_per_a) / jeq;
    c0 = load * (1.0 - jl / jeq);
  }
  /// Plastic impact at the side σ of the play: both sides take the common speed that keeps the
  /// angular momentum, J_eq ω = J_m' ω_m + J_l ω_l; the kinetic energy lost is booked. Then contact
  /// while the rotor pushes (σ τ_c ≥ 0), else the sides part with no relative speed.
  void impact(int sigma) noexcept {
    const double jm = double(compliance_.motor_side_inertia_kgm2), jeq = double(parameters_.inertia_kgm2),
                 jl = jeq - jm;
    const double wm = double(motor_velocity_), wl = double(state_.velocity_rad_per_s);
    const double w = (jm * wm + jl * wl) / jeq;
    last_impact_ = {wm, wl, w, 0.5 * (jm * wm * wm + jl * wl * wl - jeq * w * w)};
    impact_loss_j_ += last_impact_.loss_j;
    ++impacts_;
    motor_velocity_ = Scalar(w);
    state_.velocity_rad_per_s = Scalar(w);
    twist_ = Scalar(sigma * 0.5 * double(compliance_.backlash_rad));
    double cw, ci, c0;
    contact_torque_coefficients(cw, ci, c0);
    contact_ = sigma * (cw * w + ci * double(state_.current_a) + c0) >= 0.0 ? sigma : 0;
  }
  void record_event(double at_s) noexcept {
    if (events_.count >= kMaxEventsPerSample) return;
    events_.time_s[std::size_t(events_.count)] = at_s;
    events_.mode[std::size_t(events_.count)] = FrictionMode::slide_positive;
    events_.current_held[std::size_t(events_.count)] = static_cast<signed char>(contact_);
    ++events_.count;
  }
  /// One sample of the backlash plant: in the play, the sample is scanned in kBacklashScan steps
  /// for the side being reached, then the instant is bracketed on the exact solution; in contact,
  /// the release (σ τ_c turning negative) is found on the rigid closed form split at the zeros of
  /// dτ_c/dt. Each piece advances by its exact exponential.
  void backlash_step(Scalar v) noexcept {
    const double ts = two_mass_period_s_, tol = kEventTolerance * ts, half = 0.5 * double(compliance_.backlash_rad);
    double elapsed = 0.0;
    for (int e = 0; e <= kMaxEventsPerSample; ++e) {
      const double left = ts - elapsed;
      if (!(left > 0.0)) return;
      const bool last = e == kMaxEventsPerSample;
      if (contact_ == 0) {
        const bool full = elapsed == 0.0;
        const double h = left / kBacklashScan;
        BodyRows partial;  // the scan rows of a partial sample (a full one uses the cached ones)
        if (!full) partial = body_rows(gap_generator_, h, balance_terms_);
        const BodyRows& scan = full ? gap_scan_rows_ : partial;
        int sigma = 0, n = 0;
        if (!last) {
          // Probe the scan points on a copy of z, then advance the real state to the last one inside.
          std::array<Scalar, 6> z = body_state(v);
          for (; n < kBacklashScan; ++n) {
            const std::array<Scalar, 6> from = z;
            for (std::size_t k = 0; k < 4; ++k) z[k] = body_row(scan, k, from);
            if (std::abs(double(z[3])) >= half) {
              sigma = z[3] > Scalar(0) ? 1 : -1;
              break;
            }
          }
        }
        if (sigma == 0) {
          if (full) apply_body_rows(gap_rows_, v);
          else apply_body_rows(body_rows(gap_generator_, left, balance_terms_), v);
          return;
        }
        for (int k = 0; k < n; ++k) apply_body_rows(scan, v);
        auto value = [&](double t) { return sigma * twist_after(gap_generator_, t, v) - half; };
        auto escaped = [](double, double g) { return g >= 0.0; };
        const double t = bracketed_event(value, escaped, 0.0, h, tol);
        if (t > 0.0) apply_body_rows(body_rows(gap_generator_, t, balance_terms_), v);
        elapsed += double(n) * h + t;
        impact(sigma);
        record_event(elapsed);
        continue;
      }
      const int sigma = contact_;
      double cw, ci, c0;
      contact_torque_coefficients(cw, ci, c0);
      const AffineFlow2 flow(linear_generator(parameters_), double(motor_velocity_), double(state_.current_a), double(v));
      auto torque = [&](double t) { return cw * flow.velocity(t) + ci * flow.current(t) + c0; };
      std::array<double, 8> extrema{};
      const int m = last ? 0 : flow.zeros_of_rate(cw * flow.p + ci * flow.pc, cw * flow.q + ci * flow.qc, left, extrema);
      double t_release = -1.0, a = 0.0;
      for (int k = 0; k <= m && !last; ++k) {
        const double b = k < m ? extrema[std::size_t(k)] : left;
        if (sigma * torque(b) < 0.0) {
          auto value = [&](double t) { return -sigma * torque(t); };
          auto escaped = [](double, double g) { return g > 0.0; };
          t_release = bracketed_event(value, escaped, a, b, tol);
          break;
        }
        a = b;
      }
      if (t_release < 0.0) {
        if (elapsed == 0.0) apply_body_rows(contact_rows_, v);
        else apply_body_rows(body_rows(contact_generator_, left, balance_terms_), v);
        return;
      }
      if (t_release > 0.0) apply_body_rows(body_rows(contact_generator_, t_release, balance_terms_), v);
      state_.velocity_rad_per_s = motor_velocity_;  // one speed at the release
      twist_ = Scalar(sigma * half);
      contact_ = 0;
      elapsed += t_release;
      record_event(elapsed);
    }
  }

  // ------------------------------------------------------------ current limit (current_limit.hpp)

  [[nodiscard]] double limit_push(int sigma, double v, double omega) const noexcept {
    return held_push(sigma, v, double(parameters_.resistance_ohm), double(parameters_.backemf_constant_v_s_per_rad),
                     double(current_limit_a_), omega);
  }
  [[nodiscard]] HeldCurrentFlow held_flow(FrictionMode mode, int sigma) const noexcept {
    const auto& p = parameters_;
    const double j = double(p.inertia_kgm2);
    const double s = mode == FrictionMode::slide_positive ? 1.0 : mode == FrictionMode::slide_negative ? -1.0 : 0.0;
    HeldCurrentFlow flow;
    flow.stuck = mode == FrictionMode::stick;
    flow.beta = double(p.viscous_friction_nm_s_per_rad) / j;
    flow.alpha = (double(p.torque_constant_nm_per_a) * sigma * double(current_limit_a_) - double(p.load_torque_nm) -
                  s * double(p.coulomb_friction_nm)) / j;
    flow.omega0 = double(state_.velocity_rad_per_s);
    return flow;
  }

  /// The first event in (0, h] of a free (not held) mode: the friction event of `locate_event`
  /// or |i| reaching I_max (the closed form split at the zeros of di/dt), whichever is first.
  double locate_free_event(FrictionMode mode, double v, double h, bool full, FrictionMode& next_mode,
                           int& next_held) const noexcept {
    const double tol = kEventTolerance * zoh_period_s_;
    const double lim = double(current_limit_a_);
    FrictionMode after = mode;
    double t_friction = locate_event(mode, v, h, full, after);
    const SquareMatrix<4>& f4 = generators_[std::size_t(mode)];
    const double w0 = double(state_.velocity_rad_per_s), i0 = double(state_.current_a);
    double t_current = -1.0;
    int sigma = 0;
    const double horizon = t_friction >= 0.0 ? t_friction : h;  // nothing after the first event counts
    if (mode == FrictionMode::stick) {
      const double rate = -f4[1][1], i_inf = f4[1][2] * v / rate;
      auto current = [&](double t) { return i_inf + (i0 - i_inf) * std::exp(-rate * t); };
      const double i_end = current(horizon);
      if (std::abs(i_end) >= lim) {
        sigma = i_end > 0.0 ? 1 : -1;
        auto value = [&](double t) { return sigma * current(t) - lim; };
        auto escaped = [](double, double g) { return g >= 0.0; };
        t_current = bracketed_event(value, escaped, 0.0, horizon, tol);
      }
    } else {
      const AffineFlow2 flow(f4, w0, i0, v);
      std::array<double, 8> extrema{};
      const int n = flow.current_extrema(horizon, extrema);
      double a = 0.0;
      for (int k = 0; k <= n && t_current < 0.0; ++k) {
        const double b = k < n ? extrema[std::size_t(k)] : horizon;
        const double ib = flow.current(b);
        if (std::abs(ib) >= lim) {
          sigma = ib > 0.0 ? 1 : -1;
          auto value = [&](double t) { return sigma * flow.current(t) - lim; };
          auto escaped = [](double, double g) { return g >= 0.0; };
          t_current = bracketed_event(value, escaped, a, b, tol);
        }
        a = b;
      }
    }
    if (t_current >= 0.0 && (t_friction < 0.0 || t_current <= t_friction)) {
      next_mode = mode;
      next_held = sigma;
      return t_current;
    }
    next_mode = after;
    next_held = 0;
    return t_friction;
  }

  /// The first event in (0, h] of a mode held at σ I_max: a slide reaching ω = 0, or the push
  /// changing sign (the hold ends); ω is monotone while held, so each guard is tested at h.
  double locate_held_event(FrictionMode mode, int sigma, double v, double h, FrictionMode& next_mode,
                           int& next_held) const noexcept {
    if (mode == FrictionMode::stick) return -1.0;  // ω ≡ 0 and the push is constant
    const double tol = kEventTolerance * zoh_period_s_;
    const HeldCurrentFlow flow = held_flow(mode, sigma);
    const double s = mode == FrictionMode::slide_positive ? 1.0 : -1.0;
    double t_stop = -1.0, t_release = -1.0;
    if (!(s * flow.velocity(h) > 0.0)) {
      auto value = [&](double t) { return -s * flow.velocity(t); };
      auto escaped = [](double, double g) { return g >= 0.0; };
      t_stop = bracketed_event(value, escaped, 0.0, h, tol);
    }
    if (!(limit_push(sigma, v, flow.velocity(h)) > 0.0)) {
      auto value = [&](double t) { return -limit_push(sigma, v, flow.velocity(t)); };
      auto escaped = [](double, double g) { return g >= 0.0; };
      t_release = bracketed_event(value, escaped, 0.0, h, tol);
    }
    if (t_stop >= 0.0 && (t_release < 0.0 || t_stop <= t_release)) {
      next_mode = after_slide(mode, sigma * double(current_limit_a_));
      next_held = sigma;
      return t_stop;
    }
    next_mode = mode;
    next_held = 0;
    return t_release;
  }

  /// Advances a piece of length h held at σ I_max (closed form); returns ∫v_a dt over it.
  double advance_held(FrictionMode mode, int sigma, double h) noexcept {
    const auto& p = parameters_;
    const double held = sigma * double(current_limit_a_), r = double(p.resistance_ohm);
    const HeldCurrentFlow flow = held_flow(mode, sigma);
    const double d_angle = flow.angle(h);
    const double s = mode == FrictionMode::slide_positive ? 1.0 : mode == FrictionMode::slide_negative ? -1.0 : 0.0;
    double w1 = flow.velocity(h);
    if (s * w1 < 0.0) w1 = 0.0;  // rounding only
    state_.velocity_rad_per_s = Scalar(w1);
    state_.current_a = Scalar(held);
    state_.angle_rad += Scalar(d_angle);
    const double km = double(p.backemf_constant_v_s_per_rad);
    energy_.electrical_j += Scalar(held * (r * held * h + km * d_angle));
    limited_last_ = limited_last_ || h > 0.0;
    if (balance_terms_) {
      energy_.resistive_j += Scalar(r * held * held * h);
      energy_.friction_j += Scalar(double(p.viscous_friction_nm_s_per_rad) * flow.velocity_squared_integral(h) +
                                   double(p.coulomb_friction_nm) * s * d_angle);
      energy_.load_j += Scalar(double(p.load_torque_nm) * d_angle);
    }
    return r * held * h + km * d_angle;
  }

  /// `hybrid_step` with a current limit: the friction modes, each free or held (header comment).
  void hybrid_step_limited(Scalar v) noexcept {
    events_.count = 0;
    limited_last_ = false;
    const double lim = double(current_limit_a_), vd = double(v);
    if (double(state_.current_a) > lim) state_.current_a = Scalar(lim);
    if (double(state_.current_a) < -lim) state_.current_a = Scalar(-lim);
    FrictionMode mode = entry_mode();
    int held = held_entry(double(state_.current_a), double(state_.velocity_rad_per_s), vd,
                          double(parameters_.resistance_ohm), double(parameters_.backemf_constant_v_s_per_rad), lim);
    double left = zoh_period_s_, elapsed = 0.0, applied = 0.0;  // applied: ∫v_a dt
    for (int e = 0;; ++e) {
      FrictionMode next_mode = mode;
      int next_held = held;
      const bool full = e == 0;
      double t = -1.0;
      if (e < kMaxEventsPerSample)
        t = held != 0 ? locate_held_event(mode, held, vd, left, next_mode, next_held)
                      : locate_free_event(mode, vd, left, full, next_mode, next_held);
      const double piece = t < 0.0 ? left : t;
      if (held != 0) {
        applied += advance_held(mode, held, piece);
      } else if (piece > 0.0) {
        if (full && t < 0.0) advance(mode, v, modes_[std::size_t(mode)]);
        else advance_partial(mode, v, piece);
        applied += vd * piece;
      }
      if (t < 0.0) break;
      if (mode != FrictionMode::stick && next_mode != mode) state_.velocity_rad_per_s = Scalar(0);
      if (next_held != 0) state_.current_a = Scalar(next_held * lim);
      elapsed += t;
      events_.time_s[std::size_t(events_.count)] = elapsed;
      events_.mode[std::size_t(events_.count)] = next_mode;
      events_.current_held[std::size_t(events_.count)] = static_cast<signed char>(next_held);
      ++events_.count;
      mode = next_mode;
      held = next_held;
      left = zoh_period_s_ - elapsed;
      if (!(left > 0.0)) break;
    }
    terminal_mean_v_ = limited_last_ ? Scalar(applied / zoh_period_s_) : v;
  }

  /// RK4 with a current limit (header comment): per substep, held at ±I_max when i is there and
  /// the command pushes outward (di/dt := 0, v_a = R i + k_m ω), i clamped to ±I_max after it.
  void rk4_current_limited(Scalar v, Scalar h, Scalar period_s) noexcept {
    const auto& p = parameters_;
    const Scalar lim = current_limit_a_;
    const bool stick_slip = p.friction_model == FrictionModel::stick_slip && p.has_coulomb_friction();
    limited_last_ = false;
    Scalar applied = Scalar(0);
    for (int n = 0; n < substeps_; ++n) {
      if (state_.current_a > lim) state_.current_a = lim;
      if (state_.current_a < -lim) state_.current_a = -lim;
      const FrictionMode mode = stick_slip ? entry_mode() : FrictionMode::slide_positive;
      const Scalar sign = !stick_slip ? Scalar(0) : mode == FrictionMode::slide_positive ? Scalar(1)
                          : mode == FrictionMode::slide_negative ? Scalar(-1) : Scalar(0);
      const bool stuck = stick_slip && mode == FrictionMode::stick;
      const int held = held_entry(double(state_.current_a), double(state_.velocity_rad_per_s), double(v),
                                  double(p.resistance_ohm), double(p.backemf_constant_v_s_per_rad), double(lim));
      auto f = [&](Scalar omega, Scalar i) noexcept {
        Scalar friction_torque = p.viscous_friction_nm_s_per_rad * omega;
        if (stick_slip) friction_torque = friction_torque + p.coulomb_friction_nm * sign;
        else if (p.coulomb_friction_nm != Scalar(0))
          friction_torque = friction_torque + p.coulomb_friction_nm * std::tanh(omega / p.coulomb_smoothing_rad_per_s);
        const Scalar va = held != 0 ? p.resistance_ohm * i + p.backemf_constant_v_s_per_rad * omega : v;
        Derivative d;
        d.d_angle = omega;
        d.d_velocity = stuck ? Scalar(0)
                             : (p.torque_constant_nm_per_a * i - friction_torque - p.load_torque_nm) / p.inertia_kgm2;
        d.d_current = held != 0 ? Scalar(0) : (v - p.resistance_ohm * i - p.backemf_constant_v_s_per_rad * omega) / p.inductance_h;
        d.d_el = va * i;
        d.d_res = p.resistance_ohm * i * i;
        d.d_fric = friction_torque * omega;
        d.d_load = p.load_torque_nm * omega;
        return d;
      };
      const Scalar i0 = state_.current_a;
      const Derivative d = rk4_increment(f, h);
      state_.velocity_rad_per_s += d.d_velocity;
      if (sign * state_.velocity_rad_per_s < Scalar(0)) state_.velocity_rad_per_s = Scalar(0);
      if (balance_terms_) add_increment<true>(d);
      else add_increment<false>(d);
      applied += held != 0 ? p.resistance_ohm * i0 * h + p.backemf_constant_v_s_per_rad * d.d_angle : v * h;
      limited_last_ = limited_last_ || held != 0;
    }
    if (state_.current_a > lim) state_.current_a = lim;
    if (state_.current_a < -lim) state_.current_a = -lim;
    terminal_mean_v_ = limited_last_ ? applied / period_s : v;
  }


  MotorParameters<Scalar> parameters_{};
  Compliance<Scalar> compliance_{};
  bool two_mass_ok_ = false;
  double two_mass_period_s_ = 0.0;
  Scalar motor_velocity_ = Scalar(0), twist_ = Scalar(0);
  BodyRows two_mass_rows_{};
  // Backlash: the play's and the contact's generators and rows, the side in contact (0: in the play).
  SquareMatrix<6> gap_generator_{}, contact_generator_{};
  BodyRows gap_rows_{}, gap_scan_rows_{}, contact_rows_{};
  int contact_ = 0;
  double impact_loss_j_ = 0.0;
  std::uint64_t impacts_ = 0;
  BacklashImpact last_impact_{};
  Scalar current_limit_a_ = std::numeric_limits<Scalar>::infinity();
  bool has_current_limit_ = false;
  bool limited_last_ = false;
  Scalar terminal_mean_v_ = Scalar(0);
  int substeps_ = 10;
  Integrator integrator_ = Integrator::rk4;
  bool balance_terms_ = true;
  bool hybrid_ok_ = false;
  bool real_poles_ = false;
  MotorState<Scalar> state_{};
  MotorEnergy<Scalar> energy_{};
  ZohCoefficients<Scalar> zoh_{};
  double zoh_period_s_ = 0.0;
  std::array<ZohCoefficients<Scalar>, 3> modes_{};
  std::array<SquareMatrix<4>, 3> generators_{};
  StepEvents events_{};

  /// The prepared coefficients of the period before the current one (exact ZOH; `step_slow`).
  struct OtherPeriod {
    bool valid = false;
    ZohCoefficients<Scalar> zoh{};
    double zoh_period_s = 0.0;
    std::array<ZohCoefficients<Scalar>, 3> modes{};
    std::array<SquareMatrix<4>, 3> generators{};
    bool hybrid_ok = false, real_poles = false, two_mass_ok = false;
    double two_mass_period_s = 0.0;
    BodyRows two_mass_rows{}, gap_rows{}, gap_scan_rows{}, contact_rows{};
    SquareMatrix<6> gap_generator{}, contact_generator{};
  };
  OtherPeriod other_period_{};
  void swap_other_period() noexcept {
    using std::swap;
    OtherPeriod& o = other_period_;
    swap(zoh_, o.zoh);
    swap(zoh_period_s_, o.zoh_period_s);
    swap(hybrid_ok_, o.hybrid_ok);
    swap(real_poles_, o.real_poles);
    if (hybrid_ok_ || o.hybrid_ok) {
      swap(modes_, o.modes);
      swap(generators_, o.generators);
    }
    swap(two_mass_ok_, o.two_mass_ok);
    swap(two_mass_period_s_, o.two_mass_period_s);
    if (two_bodies()) {
      swap(two_mass_rows_, o.two_mass_rows);
      swap(gap_rows_, o.gap_rows);
      swap(gap_scan_rows_, o.gap_scan_rows);
      swap(contact_rows_, o.contact_rows);
      swap(gap_generator_, o.gap_generator);
      swap(contact_generator_, o.contact_generator);
    }
  }
};

}  // namespace dcservo
