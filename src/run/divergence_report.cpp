#include "dcservo/run/divergence_report.hpp"

#include <ostream>

#include "dcservo/os/safe_text.hpp"

namespace dcservo::io {

std::vector<DivergedRun> diverged_runs(const ScenarioResult& r, const std::string& where) {
  std::vector<DivergedRun> out;
  for (const auto& c : r.controllers)
    if (c.diverged_at_s) out.push_back({c.spec.name, where, *c.diverged_at_s});
  return out;
}

int report_divergence(const std::vector<DivergedRun>& runs, bool allow, std::ostream& err) {
  for (const auto& d : runs)
    err << "warning: controller '" << safe_text(d.controller) << "'" << safe_text(d.where) << " diverged at t = " << d.at_s
        << " s (docs/scenario.md, \"Divergence\"); its data is kept\n";
  return runs.empty() || allow ? 0 : kDivergedStatus;
}

}  // namespace dcservo::io
