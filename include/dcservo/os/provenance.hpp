// dcservo/os/provenance.hpp — what a result came from: dcservo's version and
// git revision, the full resolved scenario (every key of the schema with the
// value that ran, defaults included), the integrator that ran, the duration
// actually simulated and the command line. Written as "provenance" into
// every summary.json (docs/scenario.md, "Outputs").
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

/// The project version (VERSION file).
[[nodiscard]] std::string_view dcservo_version() noexcept;
/// `git describe --always --dirty` at build time; "unknown" outside a git checkout.
[[nodiscard]] std::string_view git_revision() noexcept;

/// The command line recorded in provenance (set once by the CLI's main; empty: a library call).
void set_command_line(int argc, const char* const* argv);
void set_command_line(std::string line);
[[nodiscard]] std::string command_line();

/// Every key of the schema (scenario_schema.hpp) with its value: the file's, else the default.
/// Sections are objects ("plant", "sensor", "reference"), table arrays are arrays of
/// objects ("plant.schedule" → plant.schedule[], "controller" → controller[] with "estimator");
/// controller keys are those that apply to its type and estimator method. A key with
/// no default that the file leaves out is null. Requires s.toml_text (set by the loader).
[[nodiscard]] nlohmann::json resolved_scenario_json(const Scenario& s);

/// The integrator that ran: "rk4", "exact-zoh", or "exact-zoh (RK4 while smooth coulomb_friction_nm > 0)".
[[nodiscard]] std::string integrator_run(const Scenario& s);

/// {"dcservo_version", "git_revision", "command_line", "integrator", "duration_requested_s",
///  "duration_run_s", "sample_time_s", "resolved_scenario"} for one scenario run.
[[nodiscard]] nlohmann::json provenance_json(const ScenarioResult& r);

}  // namespace dcservo::io
