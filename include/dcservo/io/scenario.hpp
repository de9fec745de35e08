// dcservo/io/scenario.hpp — a scenario file (docs/model.md §10) resolved into
// the numeric core's parameter types, and the loader that validates it.
//
// Loading reads the TOML with toml++, checks every key against the schema
// (scenario_schema.hpp: names, types, ranges, defaults), and throws
// ConfigError with file, line, key and the allowed range on the first
// problem. A loaded Scenario is valid: building and running it cannot fail.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo::io {

enum class ControllerType { smc_fixed, smc_adaptive, pid, lqr };
enum class SensorModel { ideal, encoder };

[[nodiscard]] std::string_view to_string(ControllerType t) noexcept;
[[nodiscard]] std::string_view to_string(SensorModel m) noexcept;

struct ControllerSpec {
  ControllerType type = ControllerType::smc_adaptive;
  std::string name;
  PidParameters<double> pid{};
  std::array<double, 2> lqr_q{1000.0, 1.0};
  double lqr_r_weight = 1.0;
  LqrParameters<double> lqr{};  // gain solved at load time
  SlidingModeParameters<double> smc{};
};

struct SensorSpec {
  SensorModel model = SensorModel::ideal;
  EncoderParameters<double> encoder{};
  /// Sample-time jitter (sensor_faults.hpp): max |δ_k| [s] and seed.
  double jitter_max_s = 0.0;
  std::uint64_t jitter_seed = 1;
  /// [[sensor.fault]] in sample indices, sorted by first sample.
  std::vector<SensorFault> faults;
};

struct Scenario {
  std::string name;
  std::string source;  // file name or label, for messages
  std::string toml_text;  // the TOML it was loaded from (provenance.hpp resolves every key from it)
  double duration_s = 10.0;
  double sample_time_s = 1e-3;
  int substeps = 10;
  Integrator integrator = Integrator::rk4;
  std::string preset = "qube-servo-2";
  Attachment attachment = Attachment::none;
  MotorParameters<double> motor{};
  std::vector<PlantChange<double>> schedule;
  SensorSpec sensor{};
  Reference<double> reference{};
  std::string reference_type = "ramp";
  std::vector<ControllerSpec> controllers;

  [[nodiscard]] LoopSettings<double> loop_settings() const noexcept;
};

/// Loads and validates a scenario file. Throws ConfigError.
[[nodiscard]] Scenario load_scenario_file(const std::string& path);
/// Same, from TOML text; `source_name` stands for the file in messages.
[[nodiscard]] Scenario load_scenario_string(std::string_view toml_text, const std::string& source_name);

/// Re-validates everything a scenario's run depends on (after programmatic
/// edits such as the paper command's sensor profile). Throws ConfigError.
void validate(const Scenario& s);

/// LQR gain for the paper's error model with the preset's nominal plant
/// (docs/model.md §8). Throws ConfigError if the Riccati equation has no
/// stabilising solution for these weights.
[[nodiscard]] LqrParameters<double> nominal_lqr(const std::array<double, 2>& q, double r_weight,
                                                const std::string& source);

}  // namespace dcservo::io
