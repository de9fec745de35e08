// dcservo/io/simulation.hpp — runs a loaded Scenario: one closed loop per
// controller, every sample recorded (the edge: this allocates the traces).
//
// Inputs: a validated Scenario. Output: per controller its spec, Figures and
// the time series as columns named by kSignalNames (sample_record.hpp).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/io/scenario.hpp"

namespace dcservo::io {

struct Trace {
  std::array<std::vector<double>, kSignalNames.size()> columns;
  [[nodiscard]] std::size_t size() const noexcept { return columns[0].size(); }
  [[nodiscard]] const std::vector<double>& column(std::string_view name) const;
};

struct ControllerResult {
  ControllerSpec spec;
  Figures figures;
  Trace trace;
  /// What the robust estimator did with its samples (SMC with method = "robust" only).
  std::optional<RobustEstimatorCounters> robust_estimator_counters;
};

struct ScenarioResult {
  Scenario scenario;
  std::vector<ControllerResult> controllers;
};

/// The core controller for a spec, in the given scalar type.
template <typename Scalar>
[[nodiscard]] AnyController<Scalar> make_controller(const ControllerSpec& spec);
/// The core sensor for a spec, in the given scalar type.
template <typename Scalar>
[[nodiscard]] AnySensor<Scalar> make_sensor(const SensorSpec& spec);

/// Runs controller `index` of the scenario (Scalar = double or float).
template <typename Scalar>
[[nodiscard]] ControllerResult run_controller(const Scenario& scenario, std::size_t index, bool record = true);

/// Runs every controller of the scenario in double.
[[nodiscard]] ScenarioResult run_scenario(const Scenario& scenario, bool record = true);

}  // namespace dcservo::io
