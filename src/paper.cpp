#include "dcservo/io/paper.hpp"

#include <cstdlib>
#include <map>
#include <sstream>

#include "dcservo/io/interrupt.hpp"
#include "dcservo/io/process.hpp"
#include "dcservo/io/results_writer.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/text_table.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

constexpr double kPaperSavingPct = 18.72;
const char* const kProfiles[] = {"ideal", "encoder"};
const char* const kControllerOrder[] = {"smc-fixed", "smc-adaptive", "lqr", "pid"};

const Figures* find(const PaperReport& r, const std::string& profile, const std::string& case_id,
                    const std::string& controller) {
  for (const auto& c : r.cases)
    if (c.profile == profile && c.case_id == case_id)
      for (const auto& k : c.result.controllers)
        if (k.spec.name == controller) return &k.figures;
  return nullptr;
}

std::string trim_separator(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == ';')) s.pop_back();
  return s;
}

std::string case_label(const std::string& id) { return id.substr(5); }  // "case-1-1" -> "1-1"

void evaluate_claims(PaperReport& r) {
  for (const char* profile_c : kProfiles) {
    const std::string profile = profile_c;
    // 1. adaptive uses less energy than fixed in every case; average saving.
    {
      Claim c{"adaptive_saves_energy", "adaptive-ρ SMC uses less energy (Eq. 40) than fixed-ρ SMC in every case", profile, false, {}};
      bool all = true;
      double sum = 0;
      int n = 0;
      std::ostringstream ev;
      for (const auto& e : paper_scenarios()) {
        const Figures* fx = find(r, profile, e.id, "smc-fixed");
        const Figures* ad = find(r, profile, e.id, "smc-adaptive");
        if (!fx || !ad) continue;
        const double saving = 100.0 * (fx->energy_paper_j - ad->energy_paper_j) / fx->energy_paper_j;
        all = all && ad->energy_paper_j < fx->energy_paper_j;
        sum += saving;
        ++n;
        ev << case_label(e.id) << ": " << fixed(ad->energy_paper_j, 3) << " J vs " << fixed(fx->energy_paper_j, 3)
           << " J (" << fixed(saving, 1) << " % saved); ";
      }
      c.holds = all && n > 0;
      ev << "average saving " << fixed(n ? sum / n : 0.0, 2) << " % (paper: " << fixed(kPaperSavingPct, 2) << " %)";
      c.evidence = trim_separator(ev.str());
      r.claims.push_back(c);
    }
    // 2. adaptive RMS error within about 2° (ramp) and 5° (sine).
    {
      Claim c{"adaptive_accuracy", "adaptive-ρ SMC RMS error within 2° on the ramp cases and 5° on the sine cases", profile, false, {}};
      bool all = true;
      std::ostringstream ev;
      for (const auto& e : paper_scenarios()) {
        const Figures* ad = find(r, profile, e.id, "smc-adaptive");
        if (!ad) continue;
        const double bound = std::string(e.id).substr(5, 1) == "1" ? 2.0 : 5.0;
        all = all && ad->rms_error_deg <= bound;
        ev << case_label(e.id) << ": " << fixed(ad->rms_error_deg, 3) << "° (bound " << fixed(bound, 0) << "°); ";
      }
      c.holds = all;
      c.evidence = trim_separator(ev.str());
      r.claims.push_back(c);
    }
    // 3. PID and LQR more accurate than both SMCs on the ramp cases.
    {
      Claim c{"baselines_more_accurate_on_ramp", "PID and LQR have lower RMS error than both SMCs on cases 1-1 and 1-2", profile, false, {}};
      bool all = true;
      std::ostringstream ev;
      for (const char* id : {"case-1-1", "case-1-2"}) {
        const Figures *pid = find(r, profile, id, "pid"), *lqr = find(r, profile, id, "lqr"),
                      *fx = find(r, profile, id, "smc-fixed"), *ad = find(r, profile, id, "smc-adaptive");
        if (!pid || !lqr || !fx || !ad) continue;
        const double best_smc = std::min(fx->rms_error_deg, ad->rms_error_deg);
        all = all && pid->rms_error_deg < best_smc && lqr->rms_error_deg < best_smc;
        ev << case_label(id) << ": PID " << fixed(pid->rms_error_deg, 3) << "°, LQR " << fixed(lqr->rms_error_deg, 3)
           << "°, best SMC " << fixed(best_smc, 3) << "°; ";
      }
      c.holds = all;
      c.evidence = trim_separator(ev.str());
      r.claims.push_back(c);
    }
    // 4. Energy rises with the attachment on the sine cases (every controller).
    {
      Claim c{"energy_rises_with_disk_on_sine", "every controller uses more energy in case 2-2 (disk) than in case 2-1", profile, false, {}};
      bool all = true;
      std::ostringstream ev;
      for (const char* k : kControllerOrder) {
        const Figures *no = find(r, profile, "case-2-1", k), *disk = find(r, profile, "case-2-2", k);
        if (!no || !disk) continue;
        all = all && disk->energy_paper_j > no->energy_paper_j;
        ev << k << ": " << fixed(no->energy_paper_j, 3) << " → " << fixed(disk->energy_paper_j, 3) << " J; ";
      }
      c.holds = all;
      c.evidence = trim_separator(ev.str());
      r.claims.push_back(c);
    }
  }
}

std::string make_tables(const PaperReport& r) {
  std::ostringstream md;
  md << "# dcservo paper reproduction\n\n"
        "Simulated QUBE-Servo 2 (docs/model.md defaults, Ts = 1 ms), four controllers, the four cases of Table 5. "
        "The paper's numbers come from hardware; these come from simulation.\n";
  for (const char* profile : kProfiles) {
    const auto table = [&](const std::string& title, auto value, int decimals) {
      TextTable t;
      t.header = {"controller"};
      for (const auto& e : paper_scenarios()) t.header.push_back("case " + case_label(e.id));
      for (const char* k : kControllerOrder) {
        std::vector<std::string> row{k};
        for (const auto& e : paper_scenarios()) {
          const Figures* f = find(r, profile, e.id, k);
          row.push_back(f ? fixed(value(*f), decimals) : "—");
        }
        t.rows.push_back(row);
      }
      md << "\n### " << title << " — `" << profile << "` sensor\n\n" << t.markdown();
    };
    md << "\n## Sensor profile `" << profile << "`\n";
    table("Table 7: RMS error [deg]", [](const Figures& f) { return f.rms_error_deg; }, 3);
    table("Table 8: energy by Eq. 40 [J]", [](const Figures& f) { return f.energy_paper_j; }, 3);
    table("Table 8b: electrical energy ∫v·i dt [J]", [](const Figures& f) { return f.energy_electrical_j; }, 3);
    table("Max |error| [deg]", [](const Figures& f) { return f.max_abs_error_deg; }, 3);
    table("Samples in saturation [%]", [](const Figures& f) { return 100.0 * f.saturation_fraction; }, 1);
  }
  md << "\n## The paper's claims (docs/model.md §9)\n\n| claim | profile | verdict | numbers |\n|---|---|---|---|\n";
  for (const auto& c : r.claims)
    md << "| " << c.statement << " | " << c.profile << " | " << (c.holds ? "holds" : "does not hold") << " | "
       << c.evidence << " |\n";
  return md.str();
}

}  // namespace

PaperReport compute_paper(const PaperOptions& options) {
  PaperReport report;
  if (options.progress) options.progress->set_total(std::size(kProfiles) * paper_scenarios().size());
  for (const char* profile : kProfiles) {
    for (const auto& e : paper_scenarios()) {
      Scenario sc = load_scenario_string(e.text, e.path);
      sc.sensor.model = std::string(profile) == "encoder" ? SensorModel::encoder : SensorModel::ideal;
      if (options.duration_s) sc.duration_s = *options.duration_s;
      validate(sc);
      report.cases.push_back({e.id, profile, run_scenario(sc, true, [] { throw_if_interrupted(); })});
      if (options.progress) options.progress->advance(std::string(e.id) + " " + profile);
    }
  }
  evaluate_claims(report);
  report.tables_markdown = make_tables(report);
  nlohmann::json summary;
  summary["scenario"] = {{"name", "paper reproduction (Tables 7-8)"},
                         {"cases", nlohmann::json::array()},
                         {"profiles", {"ideal", "encoder"}}};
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
  for (const auto& c : report.claims)
    summary["claims"].push_back({{"id", c.id}, {"statement", c.statement}, {"profile", c.profile},
                                 {"holds", c.holds}, {"evidence", c.evidence}});
  summary["paper_average_saving_pct"] = kPaperSavingPct;
  report.summary = summary;
  return report;
}

PaperReport run_paper(const PaperOptions& options) {
  OutputDirectory out(options.out, {options.wait});  // refuses before the work
  PaperReport report = compute_paper(options);
  for (const auto& c : report.cases) write_scenario_result(out, c.result, fs::path(c.profile) / c.case_id);
  out.write_text("tables.md", report.tables_markdown);
  out.write_text("summary.json", report.summary.dump(2) + "\n");
  if (options.plots) {
    if (options.progress) options.progress->status("drawing figures");
    std::vector<std::string> argv{options.python, "-m", "dcservo.plot", "paper", out.staging().string()};
    if (options.html) argv.push_back("--html");
    if (run_process(argv, {"PYTHONPATH=" + python_package_dir().string()}) != 0)
      throw std::runtime_error("plotting failed (" + safe_text(options.python) +
                               " -m dcservo.plot); install python3-matplotlib or pass --no-plots");
  }
  out.commit();
  return report;
}

}  // namespace dcservo::io
