#include "dcservo/run/results_writer.hpp"

#include "dcservo/run/csv_series.hpp"
#include "dcservo/os/provenance.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/run/run_warnings.hpp"

#include <cmath>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace dcservo::io {

namespace fs = std::filesystem;

nlohmann::json robust_counters_json(const RobustEstimatorCounters& c) {
  return {{"updates", c.updates},           {"unexcited", c.unexcited},
          {"settling", c.settling},         {"rejected", c.rejected},
          {"clipped", c.clipped},           {"filter_restarts", c.filter_restarts},
          {"information_resets", c.information_resets}, {"load_guarded", c.load_guarded},
          {"change_restarts", c.change_restarts}, {"load_steps", c.load_steps}};
}

nlohmann::json figures_json(const Figures& f) {
  nlohmann::json j;
  for_each_figure([&](const auto& c) {
    const bool undefined = c.needs_estimator() && !f.has_estimates;
    j[std::string(c.name)] = undefined ? nlohmann::json(nullptr) : nlohmann::json(f.*c.member);
  });
  return j;
}

/// A figure that may be undefined (NaN): null in JSON.
nlohmann::json maybe(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json move_json(const MoveFigures& m) {
  return {{"segment", m.timing.segment},
          {"start_s", m.timing.start_s},
          {"arrive_s", m.timing.arrive_s},
          {"end_s", m.timing.end_s},
          {"from_rad", m.timing.from_rad},
          {"target_rad", m.timing.target_rad},
          {"rise_time_s", maybe(m.rise_time_s)},
          {"settling_time_s", maybe(m.settling_time_s)},
          {"overshoot_pct", maybe(m.overshoot_pct)},
          {"steady_state_error_rad", maybe(m.steady_state_error_rad)},
          {"energy_paper_j", m.energy_paper_j},
          {"energy_electrical_j", m.energy_electrical_j},
          {"peak_voltage_v", m.peak_voltage_v},
          {"peak_current_a", m.peak_current_a},
          {"samples", m.samples}};
}

nlohmann::json controller_json(const ControllerResult& r) {
  nlohmann::json j;
  j["type"] = std::string(to_string(r.spec.type()));
  j["name"] = utf8_text(r.spec.name);
  j.update(figures_json(r.figures));
  j["diverged"] = r.diverged_at_s.has_value();  // divergence.hpp
  j["diverged_at_s"] = r.diverged_at_s ? nlohmann::json(*r.diverged_at_s) : nlohmann::json(nullptr);
  if (const auto& c = r.robust_estimator_counters) j["robust_estimator"] = robust_counters_json(*c);
  if (const auto& b = r.backlash) j["backlash"] = {{"impacts", b->impacts}, {"impact_loss_j", b->impact_loss_j}};
  if (!r.moves.empty()) {
    j["moves"] = nlohmann::json::array();
    for (const auto& m : r.moves) j["moves"].push_back(move_json(m));
  }
  return j;
}

std::string integrator_ran(const Scenario& s) {
  if (s.integrator == Integrator::rk4) return "rk4";
  bool linear = DcMotor<double>::is_piecewise_linear(s.motor), nonlinear = !linear;
  for (const auto& ev : s.schedule) (DcMotor<double>::is_piecewise_linear(ev.parameters) ? linear : nonlinear) = true;
  if (!linear) return "rk4";
  return nonlinear ? "exact-zoh (rk4 while smooth coulomb_friction_nm > 0)" : "exact-zoh";
}

nlohmann::json scenario_json(const Scenario& s) {
  nlohmann::json j;
  j["name"] = utf8_text(s.name);  // a name or path that is not UTF-8: its bytes as \xNN (JSON holds UTF-8)
  j["source"] = utf8_text(s.source);
  j["duration_s"] = s.duration_s;
  j["sample_time_s"] = s.sample_time_s;
  j["substeps"] = s.substeps;
  j["integrator"] = integrator_ran(s);
  j["plant"] = {{"preset", std::string(enum_text(s.preset))},
                {"attachment", std::string(enum_text(s.attachment))},
                {"inertia_kgm2", s.motor.inertia_kgm2},
                {"true_a_per_s", s.motor.first_order_a_per_s()},
                {"true_b", s.motor.first_order_b_rad_per_s2_per_v()},
                {"schedule_changes", s.schedule.size()}};
  j["sensor"] = {{"model", std::string(to_string(s.sensor.model))}};
  j["reference"] = {{"type", std::string(enum_text(s.reference_type))}};
  return j;
}

nlohmann::json summary_json(const ScenarioResult& r) {
  nlohmann::json j;
  j["scenario"] = scenario_json(r.scenario);
  j["controllers"] = nlohmann::json::array();
  for (const auto& c : r.controllers) j["controllers"].push_back(controller_json(c));
  j["diverged"] = r.diverged();
  j["provenance"] = provenance_json(r);
  if (auto w = run_warnings(r); !w.empty()) j["warnings"] = warnings_json(w);  // only when there are (run_warnings.hpp)
  return j;
}

void write_csv(std::ostream& out, const Trace& trace, bool terminal_voltage) {
  CsvSeriesWriter csv([&out](const char* data, std::size_t size) { out.write(data, std::streamsize(size)); },
                      terminal_voltage);
  SignalValues row{};
  for (std::size_t k = 0; k < trace.size(); ++k) {
    for (std::size_t j = 0; j < row.size(); ++j) row[j] = trace.columns[j][k];
    csv.add(row);
  }
  csv.finish();
}

std::string file_slug(std::string_view name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
    s += ok ? c : '_';
  }
  if (s.empty() || s[0] == '.') s = "_" + s;
  return s;
}

std::string case_folded_file_name(std::string_view file_name) {
  std::string s(file_name);
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

void write_scenario_result(OutputDirectory& out, const ScenarioResult& r, const fs::path& prefix) {
  for (const auto& c : r.controllers) {
    std::ofstream csv(out.stage(prefix / (file_slug(c.spec.name) + ".csv")), std::ios::binary);
    write_csv(csv, c.trace, r.scenario.has_terminal_voltage());
    csv.close();
    if (!csv) throw std::runtime_error("cannot write the CSV of " + c.spec.name);
  }
  out.write_text(prefix / "summary.json", summary_json(r).dump(2) + "\n");
}

}  // namespace dcservo::io
