// dcservo/run/run_warnings.hpp — warnings that say what a run's numbers hide
// (docs/scenario.md, "Warnings"): a result can look fine (exit 0, an RMS
// error) while the method it is about did not work.
//
//   estimate-off        an SMC's final Â or B̂ is more than HealthBounds::estimate_error_pct
//                       from the plant's true A, B (the paper report's health bound)
//   voltage-saturation  the voltage sat at ±V_max on more than kSaturationWarningFraction of the samples
//   current-limit       the driver's current limit held the current in more than kCurrentLimitWarningFraction
//                       of the samples (ControllerResult::current_limit_fraction)
//   gain-on-bound       a tuned gain sits on its search bound (tuning.cpp)
//
// Shown by `dcservo run` on stderr ("warning: NAME: MESSAGE"), written to
// summary.json as "warnings": [{"code", "controller", "message"}] only when
// there is one, and raised in Python as dcservo.DcservoWarning.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/paper/paper.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

/// Shares of the samples above which a limit being active is worth a warning.
inline constexpr double kSaturationWarningFraction = HealthBounds::saturation_pct / 100.0;
inline constexpr double kCurrentLimitWarningFraction = 0.10;

struct RunWarning {
  std::string code;        // estimate-off | voltage-saturation | current-limit | gain-on-bound
  std::string controller;  // the controller's name
  std::string message;     // one sentence with the numbers
};

/// The warnings of one controller's run (estimate-off, voltage-saturation, current-limit), in that order.
[[nodiscard]] std::vector<RunWarning> controller_warnings(const ControllerResult& c, const Scenario& s);
/// The warnings of every controller of a run, in scenario order.
[[nodiscard]] std::vector<RunWarning> run_warnings(const ScenarioResult& r);
/// current-limit when `active_fraction` (share of samples with the driver's
/// current limit active) exceeds kCurrentLimitWarningFraction.
[[nodiscard]] std::optional<RunWarning> current_limit_warning(const std::string& controller, double active_fraction);

[[nodiscard]] nlohmann::json warnings_json(const std::vector<RunWarning>& w);
/// "warning: CONTROLLER[WHERE]: MESSAGE" lines (`where`: e.g. " in FILE" when a run has several).
void print_warnings(const std::vector<RunWarning>& w, std::ostream& err, const std::string& where = "");

}  // namespace dcservo::io
