// dcservo/motor_parameters.hpp — physical parameters of a permanent-magnet DC
// motor with its attachment, and the first-order control model derived from them.
//
// Electrical:  L di/dt = v − R i − k_m ω                                  (Eq. 1)
// Mechanical:  J dω/dt = k_t i − b ω − τ_f − τ_load                         (Eq. 2)
//   friction_model = stick-slip (default): τ_f = τ_c sign(ω) while sliding; at
//     ω = 0 the shaft sticks while |k_t i − τ_load| ≤ τ_s (static_friction_nm,
//     0 = τ_c), docs/model.md §1;
//   friction_model = smooth: τ_f = τ_c tanh(ω/ω_ε).
// First-order control model (L neglected, Eq. 3–4, with viscous friction b):
//   ω̇ + A ω = B v,  A = (k_t k_m / R + b) / J,  B = k_t / (J R).
//
// Preset `qube-servo-2`: docs/model.md §1 (Quanser QUBE-Servo 2, paper Table 2).
// Preconditions for a physically valid set: R, L, k_t, k_m, J > 0; b, τ_c ≥ 0;
// ω_ε > 0, V_max > 0; load finite; τ_s = 0 or τ_s ≥ τ_c. `check()` (parameter_fields.hpp) names the first that fails.
#pragma once

#include <array>
#include <cmath>

#include "dcservo/parameter_fields.hpp"

namespace dcservo {

/// Attachment on the motor hub.
enum class Attachment { none, disk };
constexpr std::array<EnumText<Attachment>, 2> enum_table(EnumTag<Attachment>) noexcept {
  return {{{"none", Attachment::none}, {"disk", Attachment::disk}}};
}

/// How Coulomb friction acts (docs/model.md §1).
enum class FrictionModel { stick_slip, smooth };
constexpr std::array<EnumText<FrictionModel>, 2> enum_table(EnumTag<FrictionModel>) noexcept {
  return {{{"stick-slip", FrictionModel::stick_slip}, {"smooth", FrictionModel::smooth}}};
}

/// Rotor, hub and disk inertias of the QUBE-Servo 2 (kg·m²), J = ½ m r².
struct QubeServo2 {
  static constexpr double resistance_ohm = 8.4;
  static constexpr double inductance_h = 1.16e-3;
  static constexpr double torque_constant_nm_per_a = 0.042;
  static constexpr double backemf_constant_v_s_per_rad = 0.042;
  static constexpr double rotor_inertia_kgm2 = 4.0e-6;
  static constexpr double hub_mass_kg = 0.0106;
  static constexpr double hub_radius_m = 0.0111;
  static constexpr double disk_mass_kg = 0.053;
  static constexpr double disk_radius_m = 0.0248;
  static constexpr double voltage_limit_v = 5.0;
  static constexpr double hub_inertia_kgm2 = 0.5 * hub_mass_kg * hub_radius_m * hub_radius_m;
  static constexpr double disk_inertia_kgm2 = 0.5 * disk_mass_kg * disk_radius_m * disk_radius_m;
};

/// Quanser SRV02 (docs/model.md §1, "Presets"): the SRV02 User Manual's
/// Table 3.1. The rotor side is J_rotor + J_tach; the output-side inertia is
/// the manual's J_eq (without external load) minus η_g N² (J_rotor + J_tach),
/// so that the reflected total equals the manual's J_eq; B_eq is output-side.
struct Srv02 {
  static constexpr double resistance_ohm = 2.6;
  static constexpr double inductance_h = 0.18e-3;
  static constexpr double torque_constant_nm_per_a = 7.68e-3;
  static constexpr double backemf_constant_v_s_per_rad = 7.68e-3;
  static constexpr double rotor_inertia_kgm2 = 3.90e-7;
  static constexpr double tachometer_inertia_kgm2 = 7.06e-8;
  static constexpr double gear_efficiency = 0.90;
  static constexpr double motor_efficiency = 0.69;
  static constexpr double voltage_limit_v = 6.0;
  static constexpr double max_current_a = 1.0;
  static constexpr double disc_mass_kg = 0.04;
  static constexpr double disc_radius_m = 0.05;
  static constexpr double high_gear_ratio = 70.0;
  static constexpr double low_gear_ratio = 14.0;
  static constexpr double high_gear_equivalent_inertia_kgm2 = 2.08e-3;
  static constexpr double low_gear_equivalent_inertia_kgm2 = 9.76e-5;
  static constexpr double high_gear_viscous_nm_s_per_rad = 0.015;
  static constexpr double low_gear_viscous_nm_s_per_rad = 1.5e-4;
  static constexpr double rotor_side_inertia_kgm2 = rotor_inertia_kgm2 + tachometer_inertia_kgm2;
  /// J_l = J_eq − η_g N² (J_rotor + J_tach) for gear ratio N and the manual's J_eq.
  static constexpr double output_inertia_kgm2(double gear_ratio, double equivalent_inertia_kgm2) noexcept {
    return equivalent_inertia_kgm2 - gear_efficiency * gear_ratio * gear_ratio * rotor_side_inertia_kgm2;
  }
};

/// Full parameter set of the simulated motor (the truth the controller never sees).
template <typename Scalar>
struct MotorParameters {
  Scalar resistance_ohm = Scalar(QubeServo2::resistance_ohm);
  Scalar inductance_h = Scalar(QubeServo2::inductance_h);
  Scalar torque_constant_nm_per_a = Scalar(QubeServo2::torque_constant_nm_per_a);
  Scalar backemf_constant_v_s_per_rad = Scalar(QubeServo2::backemf_constant_v_s_per_rad);
  /// Total rotating inertia J (rotor + hub + attachment + added inertia).
  Scalar inertia_kgm2 = Scalar(QubeServo2::rotor_inertia_kgm2 + QubeServo2::hub_inertia_kgm2);
  Scalar viscous_friction_nm_s_per_rad = Scalar(0);
  Scalar coulomb_friction_nm = Scalar(0);
  /// Stick-slip (exact, hybrid) or smooth τ_c·tanh(ω/ω_ε) Coulomb friction.
  FrictionModel friction_model = FrictionModel::stick_slip;
  /// τ_s of the stick-slip model; 0 means τ_s = τ_c.
  Scalar static_friction_nm = Scalar(0);
  /// ω_ε of the smooth Coulomb friction tanh(ω/ω_ε) (friction_model = smooth only).
  Scalar coulomb_smoothing_rad_per_s = Scalar(1e-3);
  /// Constant external load torque opposing positive motion (N·m).
  Scalar load_torque_nm = Scalar(0);
  Scalar voltage_limit_v = Scalar(QubeServo2::voltage_limit_v);

  /// A of Eq. 4 (with viscous friction): (k_t k_m / R + b) / J  [1/s].
  [[nodiscard]] constexpr Scalar first_order_a_per_s() const noexcept {
    return (torque_constant_nm_per_a * backemf_constant_v_s_per_rad / resistance_ohm +
            viscous_friction_nm_s_per_rad) /
           inertia_kgm2;
  }
  /// B of Eq. 4: k_t / (J R)  [rad/s² per V].
  [[nodiscard]] constexpr Scalar first_order_b_rad_per_s2_per_v() const noexcept {
    return torque_constant_nm_per_a / (inertia_kgm2 * resistance_ohm);
  }
  /// Electrical pole R/L [1/s]; bounds the RK4 step (see dc_motor.hpp).
  [[nodiscard]] constexpr Scalar electrical_pole_per_s() const noexcept {
    return resistance_ohm / inductance_h;
  }
  /// The static friction τ_s of the stick-slip model [N·m] (static_friction_nm, or τ_c when that is 0).
  [[nodiscard]] constexpr Scalar static_friction_or_coulomb_nm() const noexcept {
    return static_friction_nm > Scalar(0) ? static_friction_nm : coulomb_friction_nm;
  }
  /// True when the plant has no friction mode at all (τ_c = 0 and, for stick-slip, τ_s = 0):
  /// then it is linear and the exact ZOH of dc_motor.hpp applies as one mode.
  [[nodiscard]] constexpr bool has_coulomb_friction() const noexcept {
    return coulomb_friction_nm != Scalar(0) ||
           (friction_model == FrictionModel::stick_slip && static_friction_nm != Scalar(0));
  }
  /// Fastest local rate of the dynamics [1/s]: the electrical pole R/L or the
  /// mechanical one at ω = 0: b/J with stick-slip friction (linear in each
  /// mode), (b + τ_c/ω_ε)/J with smooth friction (the slope of the tanh
  /// there). RK4's step must be small against both.
  [[nodiscard]] constexpr Scalar stiffest_rate_per_s() const noexcept {
    const Scalar coulomb_slope = friction_model == FrictionModel::smooth
                                     ? coulomb_friction_nm / coulomb_smoothing_rad_per_s
                                     : Scalar(0);
    const Scalar mechanical = (viscous_friction_nm_s_per_rad + coulomb_slope) / inertia_kgm2;
    const Scalar electrical = electrical_pole_per_s();
    return mechanical > electrical ? mechanical : electrical;
  }
  /// Every key in its range and J > 0 (check() names the first that is not).
  [[nodiscard]] bool is_valid() const noexcept { return check(*this).ok(); }
};

/// The keys of [plant] that are motor parameters; J is derived from the
/// geometry (scenario.hpp), so it is no key.
template <typename Scalar>
constexpr auto fields(FieldsOf<MotorParameters<Scalar>>) noexcept {
  using P = MotorParameters<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("resistance_ohm", &P::resistance_ohm, "Ω", r::positive, "Armature resistance R."),
      field("inductance_h", &P::inductance_h, "H", r::positive, "Armature inductance L."),
      field("torque_constant_nm_per_a", &P::torque_constant_nm_per_a, "N·m/A", r::positive, "Torque constant k_t."),
      field("backemf_constant_v_s_per_rad", &P::backemf_constant_v_s_per_rad, "V·s/rad", r::positive,
            "Back-EMF constant k_m."),
      internal(&P::inertia_kgm2, "Total rotating inertia J, from the geometry keys."),
      field("viscous_friction_nm_s_per_rad", &P::viscous_friction_nm_s_per_rad, "N·m·s/rad", r::nonnegative,
            "Viscous friction b."),
      field("coulomb_friction_nm", &P::coulomb_friction_nm, "N·m", r::nonnegative, "Coulomb friction τ_c."),
      field("friction_model", &P::friction_model, "", r::real,
            "Coulomb friction as stick-slip (τ_c while sliding, stuck while |k_t i − τ_load| ≤ τ_s; "
            "integrated exactly) or smooth τ_c·tanh(ω/ω_ε) (RK4)."),
      field("static_friction_nm", &P::static_friction_nm, "N·m", r::nonnegative,
            "Static friction τ_s of stick-slip; 0 means τ_c (allowed: 0 or ≥ coulomb_friction_nm)."),
      field("coulomb_smoothing_rad_per_s", &P::coulomb_smoothing_rad_per_s, "rad/s", r::positive,
            "ω_ε of τ_c·tanh(ω/ω_ε) (friction_model = \"smooth\" only)."),
      field("load_torque_nm", &P::load_torque_nm, "N·m", r::real, "Constant load torque opposing positive motion."),
      field("voltage_limit_v", &P::voltage_limit_v, "V", r::positive, "Input limit ±V_max."),
  };
}
static_assert(lists_every_member<MotorParameters<double>>());

template <typename Scalar>
constexpr Violation relations(const MotorParameters<Scalar>& p) noexcept {
  if (!ranges::positive.contains(double(p.inertia_kgm2)))
    return {"inertia_kgm2", double(p.inertia_kgm2), ranges::positive, "the total inertia J must be finite and > 0"};
  if (p.static_friction_nm != Scalar(0) && p.static_friction_nm < p.coulomb_friction_nm)
    return {"static_friction_nm", double(p.static_friction_nm), Range{double(p.coulomb_friction_nm), ranges::kInf, false, true},
            "static friction τ_s below the Coulomb friction τ_c (allowed: 0, meaning τ_c, or ≥ coulomb_friction_nm)"};
  // Each member in range can still overflow A and B of Eq. 4 (R = 1e-300, say).
  if (!ranges::positive.contains(double(p.first_order_a_per_s())))
    return {"first_order_a_per_s", double(p.first_order_a_per_s()), ranges::positive,
            "the derived A = (k_t k_m/R + b)/J must be finite and > 0"};
  if (!ranges::positive.contains(double(p.first_order_b_rad_per_s2_per_v())))
    return {"first_order_b_rad_per_s2_per_v", double(p.first_order_b_rad_per_s2_per_v()), ranges::positive,
            "the derived B = k_t/(J R) must be finite and > 0"};
  return {};
}

/// Inertia of the QUBE-Servo 2 with the given attachment [kg·m²].
constexpr double qube_servo_2_inertia_kgm2(Attachment attachment) noexcept {
  return QubeServo2::rotor_inertia_kgm2 + QubeServo2::hub_inertia_kgm2 +
         (attachment == Attachment::disk ? QubeServo2::disk_inertia_kgm2 : 0.0);
}

/// The `qube-servo-2` preset with the given attachment.
template <typename Scalar>
constexpr MotorParameters<Scalar> qube_servo_2(Attachment attachment = Attachment::none) noexcept {
  MotorParameters<Scalar> p;
  p.inertia_kgm2 = Scalar(qube_servo_2_inertia_kgm2(attachment));
  return p;
}

}  // namespace dcservo
