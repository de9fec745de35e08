#include "dcservo/run/run_warnings.hpp"

#include <cmath>

#include "dcservo/os/safe_text.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {
namespace {

std::string pct(double share) { return significant(100.0 * share, 3) + " %"; }

/// The plant in force at the end of the run (the last [[plant.schedule]] change by then).
const MotorParameters<double>& final_plant(const Scenario& s) {
  const MotorParameters<double>* p = &s.motor;
  for (const auto& ev : s.schedule)
    if (ev.at_s <= s.duration_s) p = &ev.parameters;
  return *p;
}

}  // namespace

std::vector<RunWarning> controller_warnings(const ControllerResult& c, const Scenario& s) {
  std::vector<RunWarning> out;
  const Figures& f = c.figures;
  const double bound = HealthBounds::estimate_error_pct;
  if (f.has_estimates && (!(std::fabs(f.final_a_error_pct) <= bound) || !(std::fabs(f.final_b_error_pct) <= bound))) {
    // " %" errors are |estimate − truth|/truth (metrics.hpp), the truth the plant in force at the end
    out.push_back({"estimate-off", c.spec.name,
                   "the estimator is off: final Â " + significant(f.final_a_hat_per_s, 3) + " against a true " +
                       significant(final_plant(s).first_order_a_per_s(), 3) + " 1/s (" +
                       significant(f.final_a_error_pct, 3) +
                       " %), B̂ " + significant(f.final_b_hat, 3) + " against " +
                       significant(final_plant(s).first_order_b_rad_per_s2_per_v(), 3) + " (" +
                       significant(f.final_b_error_pct, 3) + " %); bound " + significant(bound, 3) + " %"});
  }
  if (f.saturation_fraction > kSaturationWarningFraction) {
    out.push_back({"voltage-saturation", c.spec.name,
                   "the voltage is saturated at ±V_max on " + pct(f.saturation_fraction) + " of the samples (more than " +
                       pct(kSaturationWarningFraction) + "): the figures describe the limit, not the controller"});
  }
  if (auto w = current_limit_warning(c.spec.name, c.current_limit_fraction)) out.push_back(std::move(*w));
  return out;
}

std::vector<RunWarning> run_warnings(const ScenarioResult& r) {
  std::vector<RunWarning> out;
  for (const auto& c : r.controllers) {
    auto w = controller_warnings(c, r.scenario);
    out.insert(out.end(), w.begin(), w.end());
  }
  return out;
}

std::optional<RunWarning> current_limit_warning(const std::string& controller, double active_fraction) {
  if (!(active_fraction > kCurrentLimitWarningFraction)) return std::nullopt;
  return RunWarning{"current-limit", controller,
                    "the driver's current limit held the current in " + pct(active_fraction) + " of the samples (more than " +
                        pct(kCurrentLimitWarningFraction) + ")"};
}

nlohmann::json warnings_json(const std::vector<RunWarning>& w) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& x : w) j.push_back({{"code", x.code}, {"controller", x.controller}, {"message", x.message}});
  return j;
}

void print_warnings(const std::vector<RunWarning>& w, std::ostream& err, const std::string& where) {
  for (const auto& x : w) err << "warning: " << safe_text(x.controller + where) << ": " << x.message << "\n";
}

}  // namespace dcservo::io
