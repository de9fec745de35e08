// dcservo/run/results_writer.hpp — summary.json, CSV time series, and the
// all-or-nothing output directory (docs/model.md §10).
//
// The folder itself is written as one whole by OutputDirectory (output_folder.hpp).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>

#include "dcservo/os/output_folder.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

/// Every figure of figure_columns() (figures.hpp; docs/model.md §9) under its key; estimates are null without an estimator.
[[nodiscard]] nlohmann::json figures_json(const Figures& f);
/// summary.json's "robust_estimator": what the robust estimator did with its samples.
[[nodiscard]] nlohmann::json robust_counters_json(const RobustEstimatorCounters& c);
/// {"type", "name", ...figures}.
[[nodiscard]] nlohmann::json controller_json(const ControllerResult& r);
[[nodiscard]] nlohmann::json scenario_json(const Scenario& s);
/// The plant integration that runs: "exact-zoh", "rk4", or exact ZOH with RK4 while τ_c > 0 (docs/model.md §1).
[[nodiscard]] std::string integrator_ran(const Scenario& s);
/// {"scenario": ..., "controllers": [...]}.
[[nodiscard]] nlohmann::json summary_json(const ScenarioResult& r);

/// CSV with a header of kSignalNames, one row per sample (the format of csv_series.hpp).
/// voltage_terminal_v is written only when `terminal_voltage` (Scenario::has_terminal_voltage).
void write_csv(std::ostream& out, const Trace& trace, bool terminal_voltage = false);
/// A file-system-safe version of a controller name.
[[nodiscard]] std::string file_slug(std::string_view name);
/// file_slug's mapping and the collision rule of case_folded_file_name, for messages.
inline constexpr const char* kFileNameRule = "letters, digits, '-', '_', '.'; others become '_'; case is ignored";
/// The name under which file names collide on a case-insensitive file
/// system: `file_name` with ASCII letters in lower case.
[[nodiscard]] std::string case_folded_file_name(std::string_view file_name);


/// Writes summary.json and one CSV per controller for a `dcservo run`.
void write_scenario_result(OutputDirectory& out, const ScenarioResult& r, const std::filesystem::path& prefix = {});

}  // namespace dcservo::io
