// dcservo/sample_record.hpp — everything known about sample k of a run, and
// the one list of signal names used for CSV columns, plots and Python.
//
// Energies are cumulative: energy_paper_j = Σ_{j≤k} (Eq. 40 term j);
// energy_electrical_j = ∫₀^{t_{k+1}} v i dt (after the hold of v(k)), so the
// last row equals the summary figures.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace dcservo {

/// The column of voltage_terminal_v in kSignalNames: written to a CSV only for a
/// scenario with a gear or a [driver] (docs/model.md §10).
inline constexpr std::size_t kTerminalVoltageColumn = 11;

/// Fault flags of one sample (bitmask).
enum FaultFlag : std::uint32_t {
  kFaultNone = 0,
  kFaultNonFiniteCommand = 1u << 0,   // v_cmd non-finite → v = 0
  kFaultBadVoltageLimit = 1u << 1,    // V_max non-finite or ≤ 0 → v = 0
  kFaultNonFiniteMeasurement = 1u << 2,
  kFaultStuckMeasurement = 1u << 3,
  kFaultGlitchMeasurement = 1u << 4,
  kFaultSampleJitter = 1u << 5,       // the sampling instant was off by δ_k ≠ 0
  kFaultVoltageLimitDrop = 1u << 6,   // a schedule change lowered V_max at this sample
};

template <typename Scalar>
struct SampleRecord {
  Scalar time_s;
  Scalar reference_angle_rad, reference_velocity_rad_per_s, reference_acceleration_rad_per_s2;
  Scalar angle_rad, velocity_rad_per_s, current_a;               // truth at t_k
  Scalar measured_angle_rad, measured_velocity_rad_per_s;        // what the controller saw
  Scalar voltage_command_v, voltage_v;                           // v_cmd(k), applied v(k)
  Scalar angle_error_rad, velocity_error_rad_per_s;              // controller's e₁, e₂
  Scalar sliding_variable, switching_gain;                       // σ, ρ (NaN if n/a)
  Scalar estimate_a_per_s, estimate_b;                           // Â, B̂ (NaN if n/a)
  Scalar true_a_per_s, true_b;                                   // A, B in force at t_k
  Scalar energy_paper_j, energy_electrical_j;                    // cumulative
  std::uint32_t faults;
  Scalar load_estimate_rad_per_s2;                               // d̂ (robust estimator; NaN if n/a)
  Scalar period_s;                                               // true period integrated (Ts + jitter)
  Scalar voltage_terminal_v;                                     // what the driver put on the motor
};

inline constexpr std::array<std::string_view, 26> kSignalNames = {
    "t_s",
    "theta_ref_rad", "omega_ref_rad_per_s", "alpha_ref_rad_per_s2",
    "theta_rad", "omega_rad_per_s", "current_a",
    "theta_meas_rad", "omega_meas_rad_per_s",
    "voltage_cmd_v", "voltage_v", "voltage_terminal_v",
    "e1_rad", "e2_rad_per_s",
    "sigma", "rho",
    "a_hat_per_s", "b_hat",
    "a_true_per_s", "b_true",
    "energy_paper_j", "energy_electrical_j",
    "true_error_deg", "faults",
    "d_hat_rad_per_s2", "period_s",
};

/// The values of a record in the order of kSignalNames.
template <typename Scalar>
[[nodiscard]] constexpr std::array<double, kSignalNames.size()> signal_values(const SampleRecord<Scalar>& r) noexcept {
  return {double(r.time_s),
          double(r.reference_angle_rad), double(r.reference_velocity_rad_per_s), double(r.reference_acceleration_rad_per_s2),
          double(r.angle_rad), double(r.velocity_rad_per_s), double(r.current_a),
          double(r.measured_angle_rad), double(r.measured_velocity_rad_per_s),
          double(r.voltage_command_v), double(r.voltage_v), double(r.voltage_terminal_v),
          double(r.angle_error_rad), double(r.velocity_error_rad_per_s),
          double(r.sliding_variable), double(r.switching_gain),
          double(r.estimate_a_per_s), double(r.estimate_b),
          double(r.true_a_per_s), double(r.true_b),
          double(r.energy_paper_j), double(r.energy_electrical_j),
          (double(r.reference_angle_rad) - double(r.angle_rad)) * 57.29577951308232,
          double(r.faults),
          double(r.load_estimate_rad_per_s2), double(r.period_s)};
}

}  // namespace dcservo
