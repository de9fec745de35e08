// dcservo/lab/excitation.hpp — an open-loop excitation run on a scenario's
// plant and sensor, recorded as a log (docs/model.md §11).
//
// Signal (`prbs`): a level ±amplitude_v held for one bit period, the sign
// drawn at each bit from a seeded generator (a random binary sequence with a
// flat spectrum up to about 1/(2·bit_period)). `multisine`: Σ cos(2π f_n t +
// φ_n) over harmonics of 1/duration from f_min to f_max with Schroeder phases,
// scaled to peak amplitude_v. Either way, while the measured angle is outside
// ±angle_range_rad the sign of the voltage is forced towards the centre, so
// the run stays in range without a position loop.
// The plant is the scenario's (integrator, substeps, friction, load, schedule,
// inductance), started at rest; the sensor is the scenario's (encoder
// quantisation, noise). The log holds what a lab records: t_s, the applied
// voltage, encoder counts (encoder sensor) or the measured angle (ideal), and
// the simulated current plus seeded N(0, current_noise_a²) noise.
// Preconditions: 0 < amplitude_v ≤ V_max, bit_period_s ≥ Ts, duration ≥ 100·Ts.
#pragma once

#include <cstdint>
#include <string>

#include "dcservo/lab/motor_log.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::io {

enum class ExcitationSignal { prbs, multisine };

struct ExcitationOptions {
  ExcitationSignal signal = ExcitationSignal::prbs;
  double duration_s = 10.0;
  /// Peak voltage [V]; ≤ 0 means 0.6·V_max.
  double amplitude_v = 0.0;
  double bit_period_s = 0.02;
  double angle_range_rad = 6.283185307179586;
  double multisine_min_hz = 0.2;
  double multisine_max_hz = 20.0;
  double current_noise_a = 0.0;
  std::uint64_t seed = 1;
};

constexpr auto enum_table(EnumTag<ExcitationSignal>) noexcept {
  return std::array{EnumText<ExcitationSignal>{"prbs", ExcitationSignal::prbs},
                    EnumText<ExcitationSignal>{"multisine", ExcitationSignal::multisine}};
}

/// The options of `dcservo excite` / dcservo.excite (command_options.hpp).
constexpr auto fields(FieldsOf<ExcitationOptions>) noexcept {
  using O = ExcitationOptions;
  namespace r = ranges;
  return std::tuple{
      field("signal", &O::signal, "", r::real, "Excitation: a PRBS or a Schroeder multisine"),
      field("duration_s", &O::duration_s, "s", r::positive, "Length of the log"),
      field("amplitude_v", &O::amplitude_v, "V", r::nonnegative, "Peak voltage (0: 0.6·V_max)"),
      field("bit_period_s", &O::bit_period_s, "s", r::positive, "PRBS bit period"),
      field("angle_range_rad", &O::angle_range_rad, "rad", r::positive,
            "Voltage turned towards 0 outside ±this angle"),
      field("multisine_min_hz", &O::multisine_min_hz, "Hz", r::positive, "Lowest multisine frequency"),
      field("multisine_max_hz", &O::multisine_max_hz, "Hz", r::positive, "Highest multisine frequency"),
      field("current_noise_a", &O::current_noise_a, "A", r::nonnegative,
            "Std of Gaussian noise on the logged current"),
      field("seed", &O::seed, "", r::nonnegative, "Seed of the PRBS and the current noise"),
  };
}
static_assert(lists_every_member<ExcitationOptions>());

constexpr Violation relations(const ExcitationOptions& o) noexcept {
  if (!(o.multisine_min_hz < o.multisine_max_hz))
    return {"multisine_max_hz", o.multisine_max_hz, {}, "needs multisine_min_hz < multisine_max_hz"};
  return {};
}

/// The first-order model of docs/model.md §11 that the plant implies (the identification's truth).
struct FirstOrderTruth {
  double a_per_s = 0.0;
  double b_rad_per_s2_per_v = 0.0;
  double coulomb_rad_per_s2 = 0.0;
  double load_rad_per_s2 = 0.0;
};
[[nodiscard]] FirstOrderTruth first_order_truth(const MotorParameters<double>& p) noexcept;

/// Refuses options out of range (ConfigError naming the option), among them more samples than
/// max_samples() (scenario_limits.hpp, the bound of `dcservo run`).
void check_excitation(const Scenario& scenario, const ExcitationOptions& options);
/// Runs the excitation (after check_excitation).
[[nodiscard]] MotorLog excite(const Scenario& scenario, const ExcitationOptions& options);

}  // namespace dcservo::io
