// dcservo/lab/plant_summary.hpp — what a scenario's plant is, in the units of a
// datasheet and a lab manual (`dcservo plant`, Python `dcservo.plant`;
// docs/model.md §1, "What the plant is").
//
// From the plant that runs (output shaft, reflected, with the attachment):
//   J_eq, b_eq; A = (k_t' k_m'/R + b_eq)/J_eq, B = k_t'/(J_eq R) (Eq. 4);
//   K = B/A [rad/(V·s)] and τ = 1/A [s] (the first-order model ω/V = K/(τ s + 1));
//   L/R; stall torque k_t' V_max/R and no-load speed (k_t' V_max/R − τ_c')/(k_t' k_m'/R + b_eq)
//   at V_max (k_t', k_m', τ_c' the output-side constants of drivetrain.hpp);
//   the gear ratio, the backlash, and the resonance of a compliant drive
//   (null: only rigid drives are simulated so far).
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "dcservo/scenario/scenario.hpp"

namespace dcservo::io {

struct PlantSummary {
  std::string preset;
  double gear_ratio = 1.0;
  double inertia_kgm2 = 0.0;            // J_eq
  double viscous_nm_s_per_rad = 0.0;    // b_eq
  double a_per_s = 0.0, b_rad_per_s2_per_v = 0.0;
  double k_rad_per_v_s = 0.0, tau_s = 0.0;
  double electrical_time_constant_s = 0.0;
  double voltage_limit_v = 0.0;
  double stall_torque_nm = 0.0;
  double no_load_speed_rad_per_s = 0.0;
  double backlash_rad = 0.0;
  std::optional<double> resonance_hz;
  int counts_per_output_rev = 0;
  double nominal_a_per_s = 0.0, nominal_b_rad_per_s2_per_v = 0.0;
};

[[nodiscard]] PlantSummary plant_summary(const Scenario& sc);
/// The JSON of `dcservo plant --json` (keys in docs/model.md §1).
[[nodiscard]] nlohmann::json plant_summary_json(const PlantSummary& p);
/// The text `dcservo plant` prints.
[[nodiscard]] std::string plant_summary_text(const PlantSummary& p);

}  // namespace dcservo::io
