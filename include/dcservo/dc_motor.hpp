// dcservo/dc_motor.hpp — the simulated DC motor (plant truth), SPEC section 1.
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
// Integration: classical RK4 with `substeps` equal steps per period.
// Precondition: parameters valid (MotorParameters::is_valid) and
// (R/L)·h ≤ kMaxStableElectricalStep, h = Ts/substeps (checked by
// `is_step_stable`; the scenario loader refuses configurations that fail it).
// A parameter change (inertia, load) keeps θ, ω, i continuous.
#pragma once

#include <cmath>

#include "dcservo/motor_parameters.hpp"

namespace dcservo {

/// Largest (R/L)·h for which RK4 on the electrical pole is accepted. RK4's
/// real-axis stability limit is ≈ 2.785; 2.5 keeps a margin (SPEC section 1).
inline constexpr double kMaxStableElectricalStep = 2.5;

/// How DcMotor::step integrates one period.
enum class Integrator { rk4 };

template <typename Scalar>
struct MotorState {
  Scalar angle_rad = Scalar(0);
  Scalar velocity_rad_per_s = Scalar(0);
  Scalar current_a = Scalar(0);
};

template <typename Scalar>
struct MotorEnergy {
  Scalar electrical_j = Scalar(0);
  Scalar resistive_j = Scalar(0);
  Scalar friction_j = Scalar(0);
  Scalar load_j = Scalar(0);
};

template <typename Scalar>
class DcMotor {
 public:
  DcMotor() = default;
  DcMotor(const MotorParameters<Scalar>& parameters, int substeps, Integrator integrator = Integrator::rk4) noexcept
      : parameters_(parameters), substeps_(substeps < 1 ? 1 : substeps), integrator_(integrator) {}

  /// True when RK4 with this many substeps is stable at period Ts.
  [[nodiscard]] static bool is_step_stable(const MotorParameters<Scalar>& p, double period_s,
                                           int substeps) noexcept {
    return substeps >= 1 &&
           double(p.electrical_pole_per_s()) * period_s / substeps <= kMaxStableElectricalStep;
  }
  /// Smallest substep count that `is_step_stable` accepts.
  [[nodiscard]] static int min_stable_substeps(const MotorParameters<Scalar>& p,
                                               double period_s) noexcept {
    return int(std::ceil(double(p.electrical_pole_per_s()) * period_s / kMaxStableElectricalStep));
  }

  void reset(const MotorState<Scalar>& state = {}) noexcept {
    state_ = state;
    energy_ = {};
  }
  /// Change parameters from now on; the state stays continuous.
  void set_parameters(const MotorParameters<Scalar>& parameters) noexcept {
    parameters_ = parameters;
  }

  /// Integrate one period Ts with v held constant.
  void step(Scalar voltage_v, Scalar period_s) noexcept {
    const Scalar h = period_s / Scalar(substeps_);
    for (int s = 0; s < substeps_; ++s) rk4(voltage_v, h);
  }

  [[nodiscard]] const MotorState<Scalar>& state() const noexcept { return state_; }
  [[nodiscard]] const MotorEnergy<Scalar>& energy() const noexcept { return energy_; }
  [[nodiscard]] const MotorParameters<Scalar>& parameters() const noexcept { return parameters_; }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  [[nodiscard]] Integrator integrator() const noexcept { return integrator_; }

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
  Derivative derivative(Scalar v, Scalar omega, Scalar i) const noexcept {
    const auto& p = parameters_;
    const Scalar friction_torque =
        p.viscous_friction_nm_s_per_rad * omega +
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
  void rk4(Scalar v, Scalar h) noexcept {
    const Scalar w0 = state_.velocity_rad_per_s, i0 = state_.current_a;
    const Scalar half = Scalar(0.5) * h;
    const Derivative k1 = derivative(v, w0, i0);
    const Derivative k2 = derivative(v, w0 + half * k1.d_velocity, i0 + half * k1.d_current);
    const Derivative k3 = derivative(v, w0 + half * k2.d_velocity, i0 + half * k2.d_current);
    const Derivative k4 = derivative(v, w0 + h * k3.d_velocity, i0 + h * k3.d_current);
    const Scalar sixth = h / Scalar(6);
    auto comb = [&](auto member) {
      return sixth * (k1.*member + Scalar(2) * (k2.*member + k3.*member) + k4.*member);
    };
    state_.angle_rad += comb(&Derivative::d_angle);
    state_.velocity_rad_per_s += comb(&Derivative::d_velocity);
    state_.current_a += comb(&Derivative::d_current);
    energy_.electrical_j += comb(&Derivative::d_el);
    energy_.resistive_j += comb(&Derivative::d_res);
    energy_.friction_j += comb(&Derivative::d_fric);
    energy_.load_j += comb(&Derivative::d_load);
  }

  MotorParameters<Scalar> parameters_{};
  int substeps_ = 10;
  Integrator integrator_ = Integrator::rk4;
  MotorState<Scalar> state_{};
  MotorEnergy<Scalar> energy_{};
};

}  // namespace dcservo
