// dcservo/lab/identification.hpp — fits the control model of docs/model.md §11,
//   ω̇ = −A ω + B v − C·sign(ω) − d,   θ̇ = ω,
// (A = (k_t k_m/R + b)/J, B = k_t/(J R), C = τ_c/J, d = τ_load/J) to a log,
// without differentiating the raw angle.
//
// 1. Equation error (the start): θ, v, sign(ω̂) and 1 pass through the state
//    variable filter F(s) = λ²/(s + λ)²; s²Fθ + A·sFθ = B·Fv − C·F sign(ω̂) − d·F1
//    is linear in (A, B, C, d) and solved by least squares. ω̂ (for the sign
//    only) is sFθ averaged over a forward and a backward pass (zero phase).
// 2. Output error (the estimate): the model is simulated open loop on the
//    logged voltage, exactly per sample (v held, the sign of ω constant
//    between zero crossings, sticking at ω = 0 while |B v − d| ≤ C), and
//    p = (A, B, C, d, ω(0), θ offset) minimises Σ (θ_log − θ_sim)² over the
//    first (1 − holdout) of the log by Levenberg–Marquardt (Eigen, central
//    difference Jacobian).
//    The armature's inductance (τ_e = L/R, given with k_m) is not neglected:
//    eliminating i from Eqs. 1–2 gives, to first order in τ_e,
//      (1 − τ_e k_m B) ω̇ = −A ω + B v(t − τ_e) − C sign ω − d,
//    so the simulation delays the voltage by τ_e and the fitted (A', B', C', d')
//    are the model's divided by κ = 1 − τ_e k_m B; the estimates are κ·fitted
//    with κ = 1/(1 + τ_e k_m B'). τ_e = 0 fits the first-order model as it is.
// 3. Intervals: the sandwich covariance (JᵀJ)⁻¹ S (JᵀJ)⁻¹ with S the
//    Newey–West (Bartlett) estimate of the score's long-run covariance, its
//    bandwidth from the residual autocorrelation, so that correlated
//    residuals (quantisation while slow, unmodelled inductance) widen the
//    intervals; ci95 = 1.96·σ.
// 4. fit_percent = 100·(1 − ‖θ − θ̂‖/‖θ − mean θ‖) on the held-out tail, θ̂
//    simulated from t = 0 with the estimate.
// Warnings name what the data cannot separate (|correlation| of A and B, or
// of C and d, near 1; a run that never reverses fixes C = 0).
// Precondition: a validated MotorLog (motor_log.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/drivetrain.hpp"
#include "dcservo/scenario/log_constants.hpp"
#include "dcservo/lab/motor_log.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::io {

struct IdentificationOptions {
  /// Fraction of the log, at its end, kept out of the fit for fit_percent.
  double holdout_fraction = 0.3;
  /// λ of the state variable filter [rad/s].
  double filter_bandwidth_rad_per_s = 100.0;
  int max_iterations = 100;
  /// τ_e = L/R of the armature [s] (0: the first-order model as it is) and k_m,
  /// for the lag correction (see the header comment).
  double electrical_time_constant_s = QubeServo2::inductance_h / QubeServo2::resistance_ohm;
  double backemf_constant_v_s_per_rad = QubeServo2::backemf_constant_v_s_per_rad;
};

/// One identified parameter: value and half-width of its 95 % interval (NaN if not identifiable).
struct IdentifiedValue {
  double value = 0.0;
  double ci95 = 0.0;
  bool identified = true;
  /// The covariance gives the interval zero or negative width (ci95 NaN, a warning says so).
  bool degenerate = false;
};

struct Identification {
  IdentifiedValue a_per_s, b_rad_per_s2_per_v, coulomb_rad_per_s2, load_rad_per_s2;
  double initial_velocity_rad_per_s = 0.0;
  double angle_offset_rad = 0.0;
  /// The equation-error start (A, B, C, d).
  std::array<double, 4> equation_error{};
  double fit_percent = 0.0;
  double residual_rms_rad = 0.0;
  std::size_t samples = 0, fit_samples = 0;
  int iterations = 0;
  int newey_west_lags = 0;
  int reversals = 0;
  double sample_time_s = 0.0;
  /// The log's steps (uneven logs are integrated over each interval).
  double step_min_s = 0.0, step_median_s = 0.0, step_max_s = 0.0;
  bool even_steps = true;
  double electrical_time_constant_s = 0.0;
  /// κ = 1/(1 + τ_e k_m B'): the estimates are κ times the fitted first-order model's.
  double inductance_scale = 1.0;
  std::vector<std::string> warnings;
  /// For fit.png: the logged angle, the model simulated from t = 0, its velocity,
  /// the zero-phase filtered velocity of the log.
  std::vector<double> time_s, angle_rad, simulated_angle_rad, simulated_velocity_rad_per_s, filtered_velocity_rad_per_s;
};

/// Throws LogError when the estimates are not finite (a log beyond the fit's range).
[[nodiscard]] Identification identify(const MotorLog& log, const IdentificationOptions& options = {});

/// Motor constants used to turn (A, B, C, d) into a [plant] table: the motor
/// side's R, L, k_t, k_m, the gear (A and B are of the output shaft), the
/// preset plant.toml names and the rotor side's inertia J_m (0: unknown).
struct PlantConstants {
  double resistance_ohm = QubeServo2::resistance_ohm;
  double inductance_h = QubeServo2::inductance_h;
  double torque_constant_nm_per_a = QubeServo2::torque_constant_nm_per_a;
  double backemf_constant_v_s_per_rad = QubeServo2::backemf_constant_v_s_per_rad;
  double voltage_limit_v = QubeServo2::voltage_limit_v;
  std::string preset = "qube-servo-2";
  Drivetrain<double> drivetrain{};
  double rotor_inertia_kgm2 = 0.0;
  /// k_t' = η_g η_m N k_t and k_m' = N k_m: the constants of the output shaft (drivetrain.hpp).
  [[nodiscard]] double output_torque_constant() const noexcept {
    return drivetrain.gear_efficiency * drivetrain.motor_efficiency * drivetrain.gear_ratio * torque_constant_nm_per_a;
  }
  [[nodiscard]] double output_backemf_constant() const noexcept { return drivetrain.gear_ratio * backemf_constant_v_s_per_rad; }
};

/// Everything `dcservo identify` / dcservo.identify takes: how the log is read,
/// the motor constants, the fit. resolved() derives what the other parts take
/// from the constants (V_max for the log, τ_e = L/R and k_m for the fit).
struct IdentifyOptions {
  LogReadOptions read;
  PlantConstants constants;
  IdentificationOptions fit;
  [[nodiscard]] IdentifyOptions resolved() const noexcept {
    IdentifyOptions o = *this;
    o.read.voltage_limit_v = constants.voltage_limit_v;
    o.fit.electrical_time_constant_s = constants.inductance_h / constants.resistance_ohm;
    o.fit.backemf_constant_v_s_per_rad = constants.output_backemf_constant();
    return o;
  }
};

/// The options of identify (command_options.hpp): the log's, the constants', the fit's.
constexpr auto fields(FieldsOf<LogReadOptions>) noexcept {
  using O = LogReadOptions;
  return std::tuple{
      field("counts_per_rev", &O::counts_per_rev, "", ranges::closed(1, 1 << 30), "Encoder counts per revolution"),
      internal(&O::voltage_limit_v, "the constants' voltage_limit_v (IdentifyOptions::resolved)"),
      internal(&O::duty_column, "--duty-column: a signed PWM duty column instead of voltage_v"),
      field("duty_full_scale", &O::duty_full_scale, "", ranges::positive,
            "The duty that means the full supply (255: 8-bit analogWrite)"),
      field("supply_voltage_v", &O::supply_voltage_v, "V", ranges::nonnegative,
            "The supply the duty is a fraction of (with --duty-column; 0: none)"),
  };
}
constexpr auto fields(FieldsOf<PlantConstants>) noexcept {
  using O = PlantConstants;
  namespace r = ranges;
  return std::tuple{
      field("voltage_limit_v", &O::voltage_limit_v, "V", r::positive, "V_max: samples at ±V_max count as saturated"),
      field("resistance_ohm", &O::resistance_ohm, "ohm", r::positive, "Armature resistance R for plant.toml"),
      field("inductance_h", &O::inductance_h, "H", r::nonnegative, "Armature inductance L for plant.toml"),
      field("torque_constant_nm_per_a", &O::torque_constant_nm_per_a, "N·m/A", r::positive, "Torque constant k_t"),
      field("backemf_constant_v_s_per_rad", &O::backemf_constant_v_s_per_rad, "V·s/rad", r::positive,
            "Back-EMF constant k_m"),
      internal(&O::preset, "the preset plant.toml names (--scenario or log.json)"),
      opaque(&O::drivetrain, "the gear plant.toml writes (--scenario or log.json)"),
      internal(&O::rotor_inertia_kgm2, "the motor-side inertia (--scenario or log.json)"),
  };
}
constexpr auto fields(FieldsOf<IdentificationOptions>) noexcept {
  using O = IdentificationOptions;
  return std::tuple{
      field("holdout_fraction", &O::holdout_fraction, "", ranges::closed(0.05, 0.6),
            "Share of the log's end kept out of the fit"),
      internal(&O::filter_bandwidth_rad_per_s, "λ of the state variable filter"),
      internal(&O::max_iterations, "Levenberg–Marquardt iterations at most"),
      internal(&O::electrical_time_constant_s, "τ_e = L/R (IdentifyOptions::resolved)"),
      internal(&O::backemf_constant_v_s_per_rad, "k_m (IdentifyOptions::resolved)"),
  };
}
constexpr auto fields(FieldsOf<IdentifyOptions>) noexcept {
  using O = IdentifyOptions;
  return std::tuple{internal(&O::read, "how the log is read"), internal(&O::constants, "motor constants"),
                    internal(&O::fit, "the fit")};
}
static_assert(lists_every_member<LogReadOptions>() && lists_every_member<PlantConstants>() &&
              lists_every_member<IdentificationOptions>() && lists_every_member<IdentifyOptions>());

/// Physical parameters from an identification, on the output shaft:
/// J = k_t'/(B R), b = A J − k_t' k_m'/R, τ_c = C J, τ_load = d J (b and τ_c
/// clipped at 0, with a warning added); k_t', k_m' as in PlantConstants.
/// Throws LogError when J is not finite and positive (B ≤ 0: a log in which the motor does
/// not move), so no plant.toml holds inf or nan.
[[nodiscard]] MotorParameters<double> identified_motor(const Identification& id, const PlantConstants& k,
                                                       std::vector<std::string>* warnings = nullptr);

/// The constants of a scenario's motor (its nominal plant's motor side and gear).
[[nodiscard]] PlantConstants plant_constants(const struct Scenario& sc);
/// PlantConstants from a log.json (log_constants_json); counts per output turn
/// into `counts_per_rev` when the log.json has them. Throws std::runtime_error naming a missing key.
[[nodiscard]] PlantConstants plant_constants_from_json(const nlohmann::json& j, int* counts_per_rev);

/// identification.json (docs/model.md §11 keys).
[[nodiscard]] nlohmann::json identification_json(const Identification& id);
/// plant.toml: a [plant] table a scenario can use as it is (the qube-servo-2 preset, direct drive).
[[nodiscard]] std::string plant_toml(const MotorParameters<double>& m);
/// plant.toml for the motor `k` describes: its preset and gear keys, the
/// identified output-side J split as J_m = k.rotor_inertia_kgm2 (when it
/// fits) and output_inertia_kgm2 = J − η_g N² J_m, friction on the output shaft.
/// A direct drive gives plant_toml(m) with k's preset.
[[nodiscard]] std::string plant_toml(const MotorParameters<double>& output_side, const PlantConstants& k);
/// fit.csv: t_s, angle_rad, simulated_angle_rad, residual_rad, simulated_velocity_rad_per_s, filtered_velocity_rad_per_s.
[[nodiscard]] std::string fit_csv(const Identification& id);

}  // namespace dcservo::io
