// dcservo/run/divergence_report.hpp — what `dcservo run` and `dcservo paper`
// say and return when a run diverged (divergence.hpp; docs/scenario.md, "Divergence").
//
// One warning line per diverged controller on `err`:
//   warning: controller '<name>'<where> diverged at t = <t> s (docs/scenario.md, "Divergence"); its data is kept
// and the exit status: 0 when nothing diverged or divergence is allowed
// (`--allow-divergence`), else kDivergedStatus (3).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

inline constexpr int kDivergedStatus = 3;

struct DivergedRun {
  std::string controller;  // the controller's name
  std::string where;       // "" or e.g. " in case-1-1 (sensor ideal)"
  double at_s = 0.0;       // the first diverged sample's time
};

/// The diverged controllers of `r`, each with `where`.
[[nodiscard]] std::vector<DivergedRun> diverged_runs(const ScenarioResult& r, const std::string& where = "");

/// Writes one line per diverged run to `err`; returns the exit status.
[[nodiscard]] int report_divergence(const std::vector<DivergedRun>& runs, bool allow, std::ostream& err);

}  // namespace dcservo::io
