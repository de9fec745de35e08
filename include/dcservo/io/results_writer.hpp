// dcservo/io/results_writer.hpp — summary.json, CSV time series, and the
// all-or-nothing output directory (docs/model.md §10).
//
// OutputDirectory stages every file in a sibling temporary folder; commit()
// renames the files into place (summary.json last), or the whole folder when
// the target does not exist yet. Until commit() nothing in the target changes;
// a killed run leaves at most the hidden staging folder behind.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>

#include "dcservo/io/simulation.hpp"

namespace dcservo::io {

/// Every figure of docs/model.md §9 (and issue 4's) under its key; estimates are null without an estimator.
[[nodiscard]] nlohmann::json figures_json(const Figures& f);
/// {"type", "name", ...figures}.
[[nodiscard]] nlohmann::json controller_json(const ControllerResult& r);
[[nodiscard]] nlohmann::json scenario_json(const Scenario& s);
/// The plant integration that runs: "exact-zoh", "rk4", or exact ZOH with RK4 while τ_c > 0 (docs/model.md §1).
[[nodiscard]] std::string integrator_ran(const Scenario& s);
/// {"scenario": ..., "controllers": [...]}.
[[nodiscard]] nlohmann::json summary_json(const ScenarioResult& r);

/// CSV with a header of kSignalNames, one row per sample.
void write_csv(std::ostream& out, const Trace& trace);
/// A file-system-safe version of a controller name.
[[nodiscard]] std::string file_slug(std::string_view name);

class OutputDirectory {
 public:
  explicit OutputDirectory(std::filesystem::path target);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Path inside the staging folder for a relative name (parents created).
  [[nodiscard]] std::filesystem::path stage(const std::filesystem::path& relative);
  void write_text(const std::filesystem::path& relative, const std::string& text);
  [[nodiscard]] const std::filesystem::path& staging() const noexcept { return staging_; }
  [[nodiscard]] const std::filesystem::path& target() const noexcept { return target_; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

/// Writes summary.json and one CSV per controller for a `dcservo run`.
void write_scenario_result(OutputDirectory& out, const ScenarioResult& r, const std::filesystem::path& prefix = {});

}  // namespace dcservo::io
