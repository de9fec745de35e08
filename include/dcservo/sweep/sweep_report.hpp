// dcservo/sweep/sweep_report.hpp — the tables of a sweep's summary.json
// (docs/sweeps.md), through the one formatter of text_table.hpp.
//
// sweep_terminal_table: one row per controller (rows, diverged runs, the RMS
// error's p50, p95 and max with its run, the Eq. 40 energy's p50 and p95).
// sweep_tables_html: the fragment report.html embeds (tables.html): one table
// per figure of docs/model.md §9, a row per controller with mean, std, min,
// p5, p50, p95, max and the worst run; figures with no finite value show "—".
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace dcservo::io {

[[nodiscard]] std::string sweep_terminal_table(const nlohmann::json& summary);
[[nodiscard]] std::string sweep_tables_html(const nlohmann::json& summary);

}  // namespace dcservo::io
