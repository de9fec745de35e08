// src/scenario/scenario_toml.hpp — the scenario loader's entry point from a parsed
// toml++ table (private to the library: toml++ is not part of the public
// interface). Used by the sweep, which edits a parsed base scenario per run.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "dcservo/scenario/scenario.hpp"

namespace dcservo::io {

/// A scenario document as read: the table with `extends` resolved
/// (scenario_extends.cpp) and whether it extended a base.
struct ScenarioDocument {
  toml::table root;
  bool extended = false;
};

/// The text of a scenario file, after check_scenario_file (scenario_limits.hpp).
/// Throws ConfigError naming the file (shown by display_path).
[[nodiscard]] std::string read_scenario_file(const std::filesystem::path& path);

/// Parses a scenario's TOML and resolves `extends` (scenario_extends.cpp):
/// bases relative to the folder of `location`, the file's real path (which
/// opens files; `source_name` is how messages show it). Throws ConfigError
/// with the file and line of a syntax error or of the `extends` key.
[[nodiscard]] ScenarioDocument parse_scenario_toml(std::string_view text, const std::string& source_name,
                                                   const std::filesystem::path& location,
                                                   ExtendsPolicy policy = ExtendsPolicy::resolve);

/// The text a loaded scenario records for its provenance: the text as written,
/// or the resolved document when it extends a base (so a result, a sweep run
/// and tuned.toml stand alone).
[[nodiscard]] std::string scenario_text(const ScenarioDocument& d, std::string_view written);

/// Loads and validates a scenario from a parsed table; `source_name` stands
/// for the file in messages (lines are the table's source regions). With
/// `design_nominal`, that plant is the scenario's nominal (its LQRs are
/// designed and Eq. 40 priced on it) in place of the one the table gives, set
/// before the load's one Riccati solve per LQR (a sweep run designs on its
/// base's nominal plant, docs/model.md §8). With `loaded_controllers`, the
/// table's [[controller]] array is not read: those specs, loaded (and each
/// LQR's K solved) from the same tables on the same design nominal, are the
/// scenario's controllers; they are still checked against its sample time (a
/// sweep whose [[vary]] keys leave the controllers alone reads them once).
/// Throws ConfigError.
[[nodiscard]] Scenario load_scenario_table(const toml::table& root, const std::string& source_name,
                                           const MotorParameters<double>* design_nominal = nullptr,
                                           const std::vector<ControllerSpec>* loaded_controllers = nullptr);

}  // namespace dcservo::io
