// dcservo/run/figures_table.hpp — the table of a run's figures, one row per
// controller, as `dcservo run` prints it and Python's RunResult.table() and
// _repr_html_ show it: the columns are defined once, here.
#pragma once

#include <nlohmann/json.hpp>

#include "dcservo/run/text_table.hpp"

namespace dcservo::io {

/// Rows from controller summaries (the objects of summary.json's "controllers":
/// {"name", "type", ...figures}); numbers by significant(), null as "—".
/// Columns: controller, type, rms_error_deg, max_abs_error_deg, energy_paper_j,
/// energy_electrical_j, saturation_% (100 × saturation_fraction), faults (fault_count).
[[nodiscard]] TextTable figures_table(const nlohmann::json& controllers);

}  // namespace dcservo::io
