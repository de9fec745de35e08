// dcservo/drivetrain.hpp — a gearbox between the motor and the output shaft,
// reflected into the single-mass plant of dc_motor.hpp (docs/model.md §1, "Gearbox").
//
// Motor side (rotor angle θ_m = N θ_l): R, L, k_t, k_m, J_m, b_m, τ_c of
// MotorParameters. Output side: J_l, b_l, τ_cl, the load torque. Rigid and
// without play the two turn as one body on the output shaft θ_l:
//   L di/dt = v − R i − (N k_m) ω_l
//   J_eq ω̇_l = (η_g η_m N k_t) i − b_eq ω_l − (η_g N τ_c + τ_cl)·friction(ω_l) − τ_load
//   J_eq = η_g N² J_m + J_l,   b_eq = η_g N² b_m + b_l
// i.e. a MotorParameters with k_t' = η_g η_m N k_t, k_m' = N k_m, J' = J_eq,
// b' = b_eq, τ_c' = η_g N τ_c + τ_cl; R, L, ω_ε (read on the output shaft),
// the load and V_max unchanged. `reflect_to_output` is that map; with the
// defaults (N = η_g = η_m = 1, J_l = b_l = τ_cl = 0) it returns its input bit
// for bit, so the direct-drive plant is exactly section 1.
// A finite gear_stiffness_nm_per_rad k (with gear_damping_nm_s_per_rad c)
// makes a two-mass drive (`Compliance`, `two_mass_generator`): the rotor side
// on the output scale (ω_m = rotor speed / N, J_m' = η_g N² J_m,
// b_m' = η_g N² b_m) and the load (J_l, b_l) coupled by the shaft torque
// τ_s = k δ + c (ω_m − ω_l), δ the twist:
//   L di/dt = v − R i − (N k_m) ω_m
//   J_m' ω̇_m = (η_g η_m N k_t) i − b_m' ω_m − τ_s
//   J_l ω̇_l = τ_s − b_l ω_l − τ_load,   δ̇ = ω_m − ω_l
// As k → ∞ it tends to the reflected model above (J_m' + J_l = J_eq). J_l and
// b_l are the reflected plant's J_eq − J_m' and b_eq − b_m', so an inertia or
// load change of a schedule acts on the load side. backlash_rad β > 0 with
// infinite stiffness is play: the same two bodies with k = c = 0 inside it,
// one rigid body in contact (dc_motor.hpp, Backlash). `rigid()` says whether a
// drivetrain is neither.
// Preconditions: N ≥ 1, η_g, η_m ∈ (0, 1], J_l, b_l, τ_cl ≥ 0.
#pragma once

#include <cmath>
#include <limits>

#include "dcservo/matrix_exponential.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

template <typename Scalar>
struct Drivetrain {
  Scalar gear_ratio = Scalar(1);
  Scalar gear_efficiency = Scalar(1);
  Scalar motor_efficiency = Scalar(1);
  Scalar output_inertia_kgm2 = Scalar(0);
  Scalar output_viscous_friction_nm_s_per_rad = Scalar(0);
  Scalar output_coulomb_friction_nm = Scalar(0);
  Scalar backlash_rad = Scalar(0);
  Scalar gear_stiffness_nm_per_rad = std::numeric_limits<Scalar>::infinity();
  Scalar gear_damping_nm_s_per_rad = Scalar(0);

  /// No play and infinite stiffness: the reflected single-mass model is exact.
  [[nodiscard]] constexpr bool rigid() const noexcept {
    return backlash_rad == Scalar(0) && gear_stiffness_nm_per_rad == std::numeric_limits<Scalar>::infinity() &&
           gear_damping_nm_s_per_rad == Scalar(0);
  }
  /// N = η_g = η_m = 1 and nothing on the output side: the motor drives the output directly.
  [[nodiscard]] constexpr bool direct() const noexcept {
    return gear_ratio == Scalar(1) && gear_efficiency == Scalar(1) && motor_efficiency == Scalar(1) &&
           output_inertia_kgm2 == Scalar(0) && output_viscous_friction_nm_s_per_rad == Scalar(0) &&
           output_coulomb_friction_nm == Scalar(0) && rigid();
  }
};

template <typename Scalar>
constexpr auto fields(FieldsOf<Drivetrain<Scalar>>) noexcept {
  using P = Drivetrain<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("gear_ratio", &P::gear_ratio, "1", Range{1.0, r::kInf, false, true},
            "N: motor turns per output turn (docs/model.md §1, Gearbox)."),
      field("gear_efficiency", &P::gear_efficiency, "1", r::unit_open_closed,
            "η_g: output torque = η_g N × motor-side torque; reflected J and b scale by η_g N²."),
      field("motor_efficiency", &P::motor_efficiency, "1", r::unit_open_closed,
            "η_m: lumped motor losses, motor torque = η_m k_t i (as in the Quanser SRV02 model)."),
      field("output_inertia_kgm2", &P::output_inertia_kgm2, "kg·m²", r::nonnegative,
            "J_l: inertia on the output shaft (gears, shaft; the attachment is added to it)."),
      field("output_viscous_friction_nm_s_per_rad", &P::output_viscous_friction_nm_s_per_rad, "N·m·s/rad",
            r::nonnegative, "b_l: viscous friction on the output shaft."),
      field("output_coulomb_friction_nm", &P::output_coulomb_friction_nm, "N·m", r::nonnegative,
            "τ_cl: Coulomb friction on the output shaft."),
      field("backlash_rad", &P::backlash_rad, "rad", r::nonnegative,
            "β: total play between gear output and load, at the output; plastic contact (docs/model.md §1, Backlash)."),
      field("gear_stiffness_nm_per_rad", &P::gear_stiffness_nm_per_rad, "N·m/rad", r::positive_or_inf,
            "k: torsional stiffness between gear output and load; finite: a two-mass drive with its resonance "
            "(docs/model.md §1, Compliant drive); inf: rigid."),
      field("gear_damping_nm_s_per_rad", &P::gear_damping_nm_s_per_rad, "N·m·s/rad", r::nonnegative,
            "c: damping of that stiffness (a compliant drive only)."),
  };
}
static_assert(lists_every_member<Drivetrain<double>>());

/// The rigid drivetrain's plant on the output shaft (header comment). `motor`
/// holds the motor-side constants with inertia_kgm2 = J_m (rotor side) and
/// `output_inertia_kgm2` of `gear` everything on the output (J_l).
template <typename Scalar>
[[nodiscard]] constexpr MotorParameters<Scalar> reflect_to_output(const MotorParameters<Scalar>& motor,
                                                                  const Drivetrain<Scalar>& gear) noexcept {
  const Scalar n = gear.gear_ratio;
  const Scalar eta_n = gear.gear_efficiency * n;      // η_g N
  const Scalar eta_n2 = eta_n * n;                    // η_g N²
  MotorParameters<Scalar> out = motor;
  out.torque_constant_nm_per_a = gear.gear_efficiency * gear.motor_efficiency * n * motor.torque_constant_nm_per_a;
  out.backemf_constant_v_s_per_rad = n * motor.backemf_constant_v_s_per_rad;
  out.inertia_kgm2 = eta_n2 * motor.inertia_kgm2 + gear.output_inertia_kgm2;
  out.viscous_friction_nm_s_per_rad = eta_n2 * motor.viscous_friction_nm_s_per_rad + gear.output_viscous_friction_nm_s_per_rad;
  out.coulomb_friction_nm = eta_n * motor.coulomb_friction_nm + gear.output_coulomb_friction_nm;
  return out;
}

/// The two-mass drive's split of a reflected plant (header comment): the rotor side on the
/// output scale and the shaft. `active()` when the stiffness is finite.
template <typename Scalar>
struct Compliance {
  Scalar motor_side_inertia_kgm2 = Scalar(0);          // J_m' = η_g N² J_m
  Scalar motor_side_viscous_nm_s_per_rad = Scalar(0);  // b_m' = η_g N² b_m
  Scalar stiffness_nm_per_rad = std::numeric_limits<Scalar>::infinity();
  Scalar damping_nm_s_per_rad = Scalar(0);
  /// β: total play between gear output and load (with infinite stiffness; dc_motor.hpp, Backlash).
  Scalar backlash_rad = Scalar(0);
  /// A finite stiffness: the two-mass drive.
  [[nodiscard]] constexpr bool active() const noexcept {
    return stiffness_nm_per_rad < std::numeric_limits<Scalar>::infinity();
  }
  /// Play in a rigid drive: the backlash modes.
  [[nodiscard]] constexpr bool has_play() const noexcept { return backlash_rad > Scalar(0) && !active(); }
  /// ω_n = √(k (1/J_m' + 1/J_l)) [rad/s], J_l = J_eq − J_m': the two-mass resonance with the
  /// motor's electrical coupling, b and c left out (the undamped shaft mode).
  [[nodiscard]] Scalar resonance_rad_per_s(Scalar total_inertia_kgm2) const noexcept {
    const Scalar jl = total_inertia_kgm2 - motor_side_inertia_kgm2;
    return std::sqrt(stiffness_nm_per_rad * (Scalar(1) / motor_side_inertia_kgm2 + Scalar(1) / jl));
  }
  template <typename To>
  [[nodiscard]] constexpr Compliance<To> as() const noexcept {
    return {To(motor_side_inertia_kgm2), To(motor_side_viscous_nm_s_per_rad), To(stiffness_nm_per_rad),
            To(damping_nm_s_per_rad), To(backlash_rad)};
  }
};

/// The compliance of `gear` with the motor-side constants `motor` (inertia_kgm2 = J_m).
template <typename Scalar>
[[nodiscard]] constexpr Compliance<Scalar> compliance_of(const MotorParameters<Scalar>& motor,
                                                         const Drivetrain<Scalar>& gear) noexcept {
  const Scalar eta_n2 = gear.gear_efficiency * gear.gear_ratio * gear.gear_ratio;
  return {eta_n2 * motor.inertia_kgm2, eta_n2 * motor.viscous_friction_nm_s_per_rad, gear.gear_stiffness_nm_per_rad,
          gear.gear_damping_nm_s_per_rad, gear.backlash_rad};
}

/// F on z = [ω_m, i, ω_l, δ, v, 1] of the two-mass drive (header comment) for the reflected plant p
/// (J_l = J_eq − J_m', b_l = b_eq − b_m'). Precondition: c.active(), J_m' > 0, J_l > 0.
template <typename Scalar>
[[nodiscard]] SquareMatrix<6> two_mass_generator(const MotorParameters<Scalar>& p, const Compliance<Scalar>& c) noexcept {
  const double jm = double(c.motor_side_inertia_kgm2), bm = double(c.motor_side_viscous_nm_s_per_rad);
  const double jl = double(p.inertia_kgm2) - jm, bl = double(p.viscous_friction_nm_s_per_rad) - bm;
  const double k = double(c.stiffness_nm_per_rad), d = double(c.damping_nm_s_per_rad);
  const double kt = double(p.torque_constant_nm_per_a), km = double(p.backemf_constant_v_s_per_rad);
  const double r = double(p.resistance_ohm), l = double(p.inductance_h), load = double(p.load_torque_nm);
  SquareMatrix<6> f{};
  f[0] = {-(bm + d) / jm, kt / jm, d / jm, -k / jm, 0.0, 0.0};
  f[1] = {-km / l, -r / l, 0.0, 0.0, 1.0 / l, 0.0};
  f[2] = {d / jl, 0.0, -(bl + d) / jl, k / jl, 0.0, -load / jl};
  f[3] = {1.0, 0.0, -1.0, 0.0, 0.0, 0.0};
  return f;
}

}  // namespace dcservo
