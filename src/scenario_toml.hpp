// src/scenario_toml.hpp — the scenario loader's entry point from a parsed
// toml++ table (private to the library: toml++ is not part of the public
// interface). Used by the sweep, which edits a parsed base scenario per run.
#pragma once

#include <string>

#include <toml++/toml.h>

#include "dcservo/io/scenario.hpp"

namespace dcservo::io {

/// Loads and validates a scenario from a parsed table; `source_name` stands
/// for the file in messages (lines are the table's source regions). Throws ConfigError.
[[nodiscard]] Scenario load_scenario_table(const toml::table& root, const std::string& source_name);

}  // namespace dcservo::io
