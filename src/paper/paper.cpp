#include "dcservo/paper/paper.hpp"

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "dcservo/run/csv_series.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/provenance.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/text_table.hpp"

#include <toml++/toml.h>

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {


/// The case's TOML with the profile's sensor model and the shortened duration written in,
/// so that the loaded Scenario and its provenance (the resolved keys) agree.
std::string case_text(const EmbeddedScenario& e, const std::string& profile, std::optional<double> duration_s) {
  toml::table root = toml::parse(std::string_view(e.text), std::string_view(e.path));
  if (!root["sensor"].is_table()) root.insert("sensor", toml::table{});
  root["sensor"].as_table()->insert_or_assign("model", profile);
  if (duration_s) root.insert_or_assign("duration_s", *duration_s);
  std::ostringstream os;
  os << root;
  return os.str();
}

nlohmann::json paper_provenance(const PaperReport& r) {
  nlohmann::json p = {{"dcservo_version", std::string(dcservo_version())},
                      {"git_revision", std::string(git_revision())},
                      {"command_line", command_line().empty() ? nlohmann::json(nullptr) : nlohmann::json(command_line())},
                      {"integrator", r.cases.empty() ? "" : integrator_run(r.cases.front().result.scenario)},
                      {"duration_run_s", r.duration_s},
                      {"duration_scenario_s", r.scenario_duration_s},
                      {"shortened", r.shortened()},
                      {"resolved_scenarios", "<profile>/<case>/summary.json"}};
  return p;
}

}  // namespace

std::vector<DivergedRun> diverged_runs(const PaperReport& r) {
  std::vector<DivergedRun> out;
  for (const auto& c : r.cases)
    for (auto& d : diverged_runs(c.result, " in " + c.case_id + " (sensor " + c.profile + ")")) out.push_back(std::move(d));
  return out;
}

std::vector<std::string> paper_profiles() {
  std::vector<std::string> out;
  for (const auto& e : enum_table(EnumTag<SensorModel>{})) out.emplace_back(e.text);
  return out;
}

PaperReport compute_paper(const PaperOptions& options, OutputDirectory* series) {
  PaperReport report;
  const RunPoll poll = [] { throw_if_interrupted(); };
  const std::vector<std::string> profiles = paper_profiles();
  if (options.progress) options.progress->set_total(profiles.size() * paper_scenarios().size());
  for (const std::string& profile : profiles) {
    for (const auto& e : paper_scenarios()) {
      report.scenario_duration_s = load_scenario_string(e.text, e.path).duration_s;
      const Scenario sc = load_scenario_string(case_text(e, profile, options.duration_s), e.path);
      report.duration_s = sc.duration_s;
      if (series) {  // each controller's CSV streamed into <profile>/<case>/ as it runs
        ScenarioResult result;
        result.scenario = sc;
        const std::vector<ReferenceSample<double>> table = reference_table<double>(sc);
        for (std::size_t n = 0; n < sc.controllers.size(); ++n)
          result.controllers.push_back(run_controller_to_csv(*series, sc, n, fs::path(profile) / e.id, poll, table));
        report.cases.push_back({e.id, profile, std::move(result)});
      } else {
        report.cases.push_back({e.id, profile, run_scenario(sc, true, poll)});
      }
      if (options.progress) options.progress->advance(std::string(e.id) + " " + profile);
    }
  }
  evaluate_paper_claims(report);
  nlohmann::json summary;
  summary["scenario"] = {{"name", "paper reproduction (Tables 7-8)"},
                         {"cases", nlohmann::json::array()},
                         {"profiles", profiles}};
  for (const auto& e : paper_scenarios()) summary["scenario"]["cases"].push_back(e.id);
  summary["controllers"] = nlohmann::json::array();
  for (const auto& c : report.cases)
    for (const auto& k : c.result.controllers) {
      nlohmann::json j = controller_json(k);
      j["case"] = c.case_id;
      j["profile"] = c.profile;
      summary["controllers"].push_back(j);
    }
  summary["claims"] = nlohmann::json::array();
  for (const auto& c : report.claims) {
    const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    summary["claims"].push_back(
        {{"id", c.id}, {"statement", c.statement}, {"profile", c.profile}, {"holds", c.holds},
         {"evidence", c.evidence}, {"verdict", std::string(to_string(c.verdict))}, {"caveat", c.caveat},
         {"estimator_health", {{"final_a_error_pct_max", c.health.a_error_pct},
                               {"final_b_error_pct_max", c.health.b_error_pct},
                               {"saturation_pct_max", c.health.saturation_pct},
                               {"estimate_error_bound_pct", HealthBounds::estimate_error_pct},
                               {"saturation_bound_pct", HealthBounds::saturation_pct}}},
         {"paper_value", number(c.paper_value)}, {"our_value", number(c.our_value)},
         {"difference", number(c.our_value - c.paper_value)}, {"unit", c.unit}});
  }
  summary["diverged"] = !diverged_runs(report).empty();
  summary["paper_average_saving_pct"] = PaperStated::average_saving_pct;
  summary["provenance"] = paper_provenance(report);
  report.summary = summary;
  render_paper_tables(report);
  return report;
}

PaperReport run_paper(const PaperOptions& options) {
  OutputDirectory out(options.out, {options.wait, options.force});  // refuses before the work
  PaperReport report = compute_paper(options, &out);
  for (const auto& c : report.cases) {
    nlohmann::json j = summary_json(c.result);
    if (report.shortened()) {  // the case's own summary.json says so too
      j["provenance"]["shortened"] = true;
      j["provenance"]["duration_scenario_s"] = report.scenario_duration_s;
    }
    out.write_text(fs::path(c.profile) / c.case_id / "summary.json", j.dump(2) + "\n");
  }
  const auto write_tables = [&] {
    out.write_text("tables.md", report.tables_markdown);
    out.write_text("tables.html", report.tables_html);
    out.write_text("summary.json", report.summary.dump(2) + "\n");
  };
  write_tables();
  if (options.plots) {
    if (options.progress) options.progress->status("drawing figures");
    std::vector<std::string> args{"paper", out.staging().string()};
    if (options.html) args.push_back("--html");
    if (options.quiet) args.push_back("--quiet");
    if (run_python_module(options.python, "dcservo.plot", args) != 0) {
      // The data stays: the tables, summary.json and CSVs are written, the failure is recorded in them.
      report.plot_error = safe_text(options.python) + " -m dcservo.plot failed; install python3-matplotlib or pass --no-plots";
      report.summary["plot_error"] = report.plot_error;
      render_paper_tables(report);
      write_tables();
    }
  }
  out.commit();
  return report;
}

}  // namespace dcservo::io
