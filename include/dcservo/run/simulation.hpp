// dcservo/run/simulation.hpp — runs a loaded Scenario: one closed loop per
// controller, every sample recorded (the edge: this allocates the traces).
//
// Inputs: a validated Scenario. Output: per controller its spec, Figures and
// the time series as columns named by kSignalNames (sample_record.hpp), either
// held in a Trace (memory grows with the duration: Python, tests) or handed
// sample by sample to a SampleSink (csv_series.hpp streams them to a file).
// The controllers of a scenario share one reference: `reference_table`
// evaluates it once for all their runs (the same values each run would
// compute, so the results do not change).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/move_figures.hpp"

namespace dcservo::io {

struct Trace {
  std::array<std::vector<double>, kSignalNames.size()> columns;
  [[nodiscard]] std::size_t size() const noexcept { return columns[0].size(); }
  [[nodiscard]] const std::vector<double>& column(std::string_view name) const;
};

/// What the play of a drive with backlash did over a run (DcMotor::impacts, impact_loss_j).
struct BacklashFigures {
  std::uint64_t impacts = 0;
  double impact_loss_j = 0.0;
};

struct ControllerResult {
  ControllerSpec spec;
  Figures figures;
  /// Figures per move segment (Scenario::move_segments; empty for other references).
  std::vector<MoveFigures> moves;
  Trace trace;
  /// What the robust estimator did with its samples (SMC with method = "robust" only).
  std::optional<RobustEstimatorCounters> robust_estimator_counters;
  /// Time of the first diverged sample (divergence.hpp), if the run diverged.
  std::optional<double> diverged_at_s;
  /// Share of the samples in which the driver's current limit held the current (0 without one).
  double current_limit_fraction = 0.0;
  /// The impacts and their kinetic energy loss (a scenario with backlash only).
  std::optional<BacklashFigures> backlash;
};

struct ScenarioResult {
  Scenario scenario;
  std::vector<ControllerResult> controllers;
  /// True when any controller's run diverged (divergence.hpp).
  [[nodiscard]] bool diverged() const noexcept {
    for (const auto& c : controllers)
      if (c.diverged_at_s) return true;
    return false;
  }
};

/// One sample's signal values, in the order of kSignalNames.
using SignalValues = std::array<double, kSignalNames.size()>;
/// Receives every sample of a run as it is computed; may throw to stop the run.
using SampleSink = std::function<void(const SignalValues&)>;

/// Called every kPollSamples samples of a run (e.g. to check for Ctrl-C); may throw to stop the run.
using RunPoll = std::function<void()>;
inline constexpr std::uint64_t kPollSamples = 4096;

/// A scenario's reference in the given scalar type.
template <typename To>
[[nodiscard]] Reference<To> convert_reference(const Reference<double>& reference);
/// The core controller for a spec, in the given scalar type.
template <typename Scalar>
[[nodiscard]] AnyController<Scalar> make_controller(const ControllerSpec& spec);
/// The core sensor for a spec, in the given scalar type.
template <typename Scalar>
[[nodiscard]] AnySensor<Scalar> make_sensor(const SensorSpec& spec);

/// Runs longer than this many samples evaluate the reference in the loop
/// instead of sharing a table (24 MiB in double).
inline constexpr std::uint64_t kMaxTabulatedSamples = std::uint64_t(1) << 20;
/// The scenario's reference at every sample, tabulate() of reference.hpp;
/// empty when the run has more than kMaxTabulatedSamples samples.
template <typename Scalar>
[[nodiscard]] std::vector<ReferenceSample<Scalar>> tabulated_reference(const Scenario& scenario);
/// tabulated_reference when its runs share it (two controllers or more), else empty.
template <typename Scalar>
[[nodiscard]] std::vector<ReferenceSample<Scalar>> reference_table(const Scenario& scenario);
/// A scenario's reference table as the runs take it.
template <typename Scalar>
using ReferenceTable = std::span<const ReferenceSample<Scalar>>;

/// Runs controller `index` of the scenario (Scalar = double or float); with
/// `record` every sample is kept in the result's trace. `table`, when not
/// empty, is reference_table<Scalar>(scenario).
template <typename Scalar>
[[nodiscard]] ControllerResult run_controller(const Scenario& scenario, std::size_t index, bool record = true,
                                              const RunPoll& poll = {}, ReferenceTable<Scalar> table = {});
/// The same run, every sample handed to `sink` instead (the result's trace stays empty).
template <typename Scalar>
[[nodiscard]] ControllerResult run_controller(const Scenario& scenario, std::size_t index, const SampleSink& sink,
                                              const RunPoll& poll = {}, ReferenceTable<Scalar> table = {});

/// Runs every controller of the scenario in double.
[[nodiscard]] ScenarioResult run_scenario(const Scenario& scenario, bool record = true, const RunPoll& poll = {});

}  // namespace dcservo::io
