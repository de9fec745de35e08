// dcservo/datasheet_motor.hpp — a DC motor described the way makers publish
// it, turned into the constants of section 1 (docs/model.md §1, "A motor from a datasheet").
//
// The sheet's operating points of the steady-state motor at the rated voltage V:
//   stall (ω = 0):          I_s = V/R,            τ_s = k_t I_s   (friction at stall neglected, as sheets do)
//   no load (no output torque): k_t I_0 = τ_c,    V = R I_0 + k_m ω_0
// hence
//   R = V / I_s,   k_t = τ_s / I_s,   k_m = (V − R I_0) / ω_0 (ω_0 in rad/s),   τ_c = k_t I_0,
// the no-load current's torque booked as Coulomb friction (viscous friction 0).
// Optional: rotor inertia and inductance (0: not on the sheet, the base value stays).
// Input: the sheet and the parameters it overrides; output: those parameters
// with R, k_t, k_m, τ_c (and J, L when given) from the sheet.
// Preconditions (`datasheet_problem` names the first that fails): every
// value > 0 except the optional ones (≥ 0), I_0 < I_s, so that V − R I_0 > 0.
#pragma once

#include <string_view>

#include "dcservo/motor_parameters.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct DatasheetMotor {
  Scalar rated_voltage_v = Scalar(12);
  Scalar stall_torque_nm = Scalar(0);
  Scalar stall_current_a = Scalar(0);
  Scalar no_load_speed_rpm = Scalar(0);
  Scalar no_load_current_a = Scalar(0);
  Scalar rotor_inertia_kgm2 = Scalar(0);
  Scalar inductance_h = Scalar(0);
};

template <typename Scalar>
constexpr auto fields(FieldsOf<DatasheetMotor<Scalar>>) noexcept {
  using P = DatasheetMotor<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("rated_voltage_v", &P::rated_voltage_v, "V", r::positive, "Rated (nominal) voltage V of the sheet."),
      field("stall_torque_nm", &P::stall_torque_nm, "N·m", r::positive, "Stall torque τ_s at V (required)."),
      field("stall_current_a", &P::stall_current_a, "A", r::positive, "Stall current I_s at V (required)."),
      field("no_load_speed_rpm", &P::no_load_speed_rpm, "rpm", r::positive, "No-load speed at V (required)."),
      field("no_load_current_a", &P::no_load_current_a, "A", r::positive,
            "No-load current I_0 at V (required; < stall_current_a)."),
      field("rotor_inertia_kgm2", &P::rotor_inertia_kgm2, "kg·m²", r::nonnegative,
            "Rotor inertia; 0: not on the sheet (plant.rotor_inertia_kgm2 stays)."),
      field("inductance_h", &P::inductance_h, "H", r::nonnegative,
            "Terminal inductance; 0: not on the sheet (plant.inductance_h stays)."),
  };
}
static_assert(lists_every_member<DatasheetMotor<double>>());

/// The key of the first datasheet relation that fails, and why; empty when the sheet is consistent.
template <typename Scalar>
[[nodiscard]] constexpr std::string_view datasheet_problem(const DatasheetMotor<Scalar>& s) noexcept {
  if (!(s.no_load_current_a < s.stall_current_a))
    return "no_load_current_a: must be below stall_current_a (the no-load current is the friction's share)";
  return {};
}

/// `base` with R, k_t, k_m, τ_c (and J_m, L when given) from the sheet (header comment).
template <typename Scalar>
[[nodiscard]] constexpr MotorParameters<Scalar> motor_from_datasheet(const DatasheetMotor<Scalar>& s,
                                                                     MotorParameters<Scalar> base) noexcept {
  const Scalar r = s.rated_voltage_v / s.stall_current_a;
  const Scalar kt = s.stall_torque_nm / s.stall_current_a;
  const Scalar omega0 = s.no_load_speed_rpm * Scalar(6.283185307179586 / 60.0);
  base.resistance_ohm = r;
  base.torque_constant_nm_per_a = kt;
  base.backemf_constant_v_s_per_rad = (s.rated_voltage_v - r * s.no_load_current_a) / omega0;
  base.coulomb_friction_nm = kt * s.no_load_current_a;
  base.viscous_friction_nm_s_per_rad = Scalar(0);
  if (s.rotor_inertia_kgm2 > Scalar(0)) base.inertia_kgm2 = s.rotor_inertia_kgm2;
  if (s.inductance_h > Scalar(0)) base.inductance_h = s.inductance_h;
  return base;
}

}  // namespace dcservo
