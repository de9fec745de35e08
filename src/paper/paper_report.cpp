// The paper reproduction's verdicts and tables (paper.hpp): the claims of
// docs/model.md §9 with the estimator's health beside each verdict and the
// paper's stated numbers beside ours; Tables 7–8 per sensor profile; all
// rendered once as Markdown (tables.md) and once as HTML (report.html) from
// the same TextTable cells.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "dcservo/paper/paper.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {

namespace {

constexpr double kPaperSavingPct = PaperStated::average_saving_pct;
constexpr double kRampBoundDeg = PaperStated::ramp_rms_bound_deg;
constexpr double kSineBoundDeg = PaperStated::sine_rms_bound_deg;
// The cases, their plants, references and controllers are those of
// scenarios/paper/*.toml (paper_scenarios()); a claim picks its cases by their
// reference and attachment and its controllers by type.
const std::vector<std::string> kProfiles = paper_profiles();
constexpr ControllerType kSmcFixed = ControllerType::smc_fixed, kSmcAdaptive = ControllerType::smc_adaptive;
const std::vector<ControllerType> kSmcList{kSmcFixed, kSmcAdaptive};

const PaperCaseResult* find_case(const PaperReport& r, const std::string& profile, const std::string& case_id) {
  for (const auto& c : r.cases)
    if (c.profile == profile && c.case_id == case_id) return &c;
  return nullptr;
}
const ControllerResult* find_run(const PaperReport& r, const std::string& profile, const std::string& case_id,
                                 ControllerType controller) {
  if (const PaperCaseResult* c = find_case(r, profile, case_id))
    for (const auto& k : c->result.controllers)
      if (k.spec.type() == controller) return &k;
  return nullptr;
}
const Figures* find(const PaperReport& r, const std::string& profile, const std::string& case_id,
                    ControllerType controller) {
  const ControllerResult* k = find_run(r, profile, case_id, controller);
  return k ? &k->figures : nullptr;
}
std::string name_of(ControllerType t) { return std::string(to_string(t)); }

/// The controller types of the first case, in its order (the rows of Tables 7–8).
std::vector<ControllerType> controller_order(const PaperReport& r) {
  std::vector<ControllerType> out;
  if (!r.cases.empty())
    for (const auto& k : r.cases.front().result.controllers) out.push_back(k.spec.type());
  return out;
}

/// The ids of the cases (one profile's runs) whose scenario satisfies `keep`, in file order.
template <typename Keep>
std::vector<std::string> cases_where(const PaperReport& r, const std::string& profile, Keep keep) {
  std::vector<std::string> out;
  for (const auto& c : r.cases)
    if (c.profile == profile && keep(c.result.scenario)) out.push_back(c.case_id);
  return out;
}
bool is_ramp(const Scenario& s) { return s.reference_type == ReferenceKind::ramp; }
bool is_sine(const Scenario& s) { return s.reference_type == ReferenceKind::sine; }

std::string trim_separator(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == ';')) s.pop_back();
  return s;
}

std::string case_label(const std::string& id) { return id.substr(id.find('-') + 1); }  // "case-1-1" -> "1-1"
/// "cases 1-1 and 1-2", "case 2-1".
std::string case_list(const std::vector<std::string>& ids) {
  std::string s = ids.size() == 1 ? "case " : "cases ";
  for (std::size_t n = 0; n < ids.size(); ++n)
    s += (n == 0 ? "" : n + 1 == ids.size() ? " and " : ", ") + case_label(ids[n]);
  return s;
}
std::string sig(double x) { return significant(x); }
/// A number as stated, without padding: 18.72, 2, 10.
std::string plain(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

/// Worst estimator figures of the given SMCs over the given cases.
EstimatorHealth health_of(const PaperReport& r, const std::string& profile, const std::vector<std::string>& cases,
                          const std::vector<ControllerType>& controllers) {
  EstimatorHealth h;
  h.a_error_pct = h.b_error_pct = h.saturation_pct = -1;
  for (const auto& case_id : cases) {
    const PaperCaseResult* pc = find_case(r, profile, case_id);
    for (const auto k : controllers) {
      const ControllerResult* run = find_run(r, profile, case_id, k);
      if (!run || !pc) continue;
      const Figures& f = run->figures;
      const std::string where = name_of(k) + " " + case_label(case_id);
      if (100.0 * f.saturation_fraction > h.saturation_pct) {
        h.saturation_pct = 100.0 * f.saturation_fraction;
        h.saturation_where = where;
      }
      if (!f.has_estimates) continue;
      h.a_error_pct = std::max(h.a_error_pct, std::fabs(f.final_a_error_pct));
      if (std::fabs(f.final_b_error_pct) > h.b_error_pct) {
        h.b_error_pct = std::fabs(f.final_b_error_pct);
        h.b_where = where;
        h.b_hat = f.final_b_hat;
        h.b_true = pc->result.scenario.motor.first_order_b_rad_per_s2_per_v();
      }
    }
  }
  h.a_error_pct = std::max(h.a_error_pct, 0.0);
  h.b_error_pct = std::max(h.b_error_pct, 0.0);
  h.saturation_pct = std::max(h.saturation_pct, 0.0);
  return h;
}

std::string health_text(const EstimatorHealth& h) {
  return "final Â off by ≤ " + sig(h.a_error_pct) + " %, B̂ off by ≤ " + sig(h.b_error_pct) +
         " %; saturated ≤ " + sig(h.saturation_pct) + " % of samples" +
         (h.saturation_where.empty() || h.saturation_pct == 0 ? "" : " (" + h.saturation_where + ")");
}

std::string caveat_of(const EstimatorHealth& h) {
  std::vector<std::string> parts;
  if (!h.estimates_ok())
    parts.push_back("the estimator is off (B̂ " + sig(h.b_hat) + " against a true " + sig(h.b_true) + ", " +
                    h.b_where + "; bound " + plain(HealthBounds::estimate_error_pct) + " %)");
  if (!h.saturation_ok())
    parts.push_back("the SMC saturates " + sig(h.saturation_pct) + " % of the time (" + h.saturation_where +
                    "; bound " + plain(HealthBounds::saturation_pct) + " %)");
  std::string s;
  for (std::size_t n = 0; n < parts.size(); ++n) s += (n ? " and " : "") + parts[n];
  return s;
}

void finish(Claim& c, const PaperReport& r, const std::vector<std::string>& cases,
            const std::vector<ControllerType>& controllers) {
  c.health = health_of(r, c.profile, cases, controllers);
  c.caveat = (c.health.estimates_ok() && c.health.saturation_ok()) ? "" : caveat_of(c.health);
  c.verdict = !c.holds ? Verdict::fails : c.caveat.empty() ? Verdict::holds : Verdict::holds_but;
  if (c.verdict != Verdict::holds_but) c.caveat.clear();
}

std::vector<std::string> all_cases() {
  std::vector<std::string> out;
  for (const auto& e : paper_scenarios()) out.push_back(e.id);
  return out;
}

}  // namespace

std::string shortened_mark(const PaperReport& r) {
  if (!r.shortened()) return "";
  return " — shortened run: " + plain(r.duration_s) + " s of " + plain(r.scenario_duration_s) + " s";
}

std::string_view to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::holds: return "holds";
    case Verdict::holds_but: return "holds, but";
    case Verdict::fails: break;
  }
  return "does not hold";
}

void evaluate_paper_claims(PaperReport& r) {
  for (const std::string& profile : kProfiles) {
    const std::vector<std::string> ramps = cases_where(r, profile, is_ramp);
    const std::vector<std::string> sine_none =
        cases_where(r, profile, [](const Scenario& s) { return is_sine(s) && s.attachment == Attachment::none; });
    const std::vector<std::string> sine_disk =
        cases_where(r, profile, [](const Scenario& s) { return is_sine(s) && s.attachment == Attachment::disk; });
    // 1. adaptive uses less energy than fixed in every case; average saving.
    {
      Claim c;
      c.id = "adaptive_saves_energy";
      c.statement = "adaptive-ρ SMC uses less energy (Eq. 40) than fixed-ρ SMC in every case";
      c.profile = profile;
      bool all = true;
      double sum = 0;
      int n = 0;
      std::ostringstream ev;
      for (const auto& e : paper_scenarios()) {
        const Figures* fx = find(r, profile, e.id, kSmcFixed);
        const Figures* ad = find(r, profile, e.id, kSmcAdaptive);
        if (!fx || !ad) continue;
        const double saving = 100.0 * (fx->energy_paper_j - ad->energy_paper_j) / fx->energy_paper_j;
        all = all && ad->energy_paper_j < fx->energy_paper_j;
        sum += saving;
        ++n;
        ev << case_label(e.id) << ": " << sig(ad->energy_paper_j) << " J vs " << sig(fx->energy_paper_j) << " J ("
           << sig(saving) << " % saved); ";
      }
      c.holds = all && n > 0;
      ev << "average saving " << sig(n ? sum / n : 0.0) << " %";
      c.evidence = trim_separator(ev.str());
      c.stated_quantity = "average energy saving";
      c.paper_value = kPaperSavingPct;
      c.our_value = n ? sum / n : std::nan("");
      c.unit = "%";
      finish(c, r, all_cases(), kSmcList);
      r.claims.push_back(c);
    }
    // 2. adaptive RMS error within about 2° (ramp) and 5° (sine).
    {
      Claim c;
      c.id = "adaptive_accuracy";
      c.statement = "adaptive-ρ SMC RMS error within 2° on the ramp cases and 5° on the sine cases";
      c.profile = profile;
      bool all = true;
      std::ostringstream ev;
      double worst_margin = -1e300, worst_rms = 0, worst_bound = 0;
      for (const auto& e : paper_scenarios()) {
        const Figures* ad = find(r, profile, e.id, kSmcAdaptive);
        const PaperCaseResult* pc = find_case(r, profile, e.id);
        if (!ad || !pc) continue;
        const double bound = is_ramp(pc->result.scenario) ? kRampBoundDeg : kSineBoundDeg;
        all = all && ad->rms_error_deg <= bound;
        if (ad->rms_error_deg - bound > worst_margin) {
          worst_margin = ad->rms_error_deg - bound;
          worst_rms = ad->rms_error_deg;
          worst_bound = bound;
        }
        ev << case_label(e.id) << ": " << sig(ad->rms_error_deg) << "° (bound " << fixed(bound, 0) << "°); ";
      }
      c.holds = all;
      c.evidence = trim_separator(ev.str());
      c.stated_quantity = "RMS error bound, closest case";
      c.paper_value = worst_bound;
      c.our_value = worst_rms;
      c.unit = "°";
      finish(c, r, all_cases(), {kSmcAdaptive});
      r.claims.push_back(c);
    }
    // 3. PID and LQR more accurate than both SMCs on the ramp cases.
    {
      Claim c;
      c.id = "baselines_more_accurate_on_ramp";
      c.statement = "PID and LQR have lower RMS error than both SMCs on " + case_list(ramps);
      c.profile = profile;
      bool all = true;
      std::ostringstream ev;
      for (const std::string& id : ramps) {
        const Figures *pid = find(r, profile, id, ControllerType::pid), *lqr = find(r, profile, id, ControllerType::lqr),
                      *fx = find(r, profile, id, kSmcFixed), *ad = find(r, profile, id, kSmcAdaptive);
        if (!pid || !lqr || !fx || !ad) continue;
        const double best_smc = std::min(fx->rms_error_deg, ad->rms_error_deg);
        all = all && pid->rms_error_deg < best_smc && lqr->rms_error_deg < best_smc;
        ev << case_label(id) << ": PID " << sig(pid->rms_error_deg) << "°, LQR " << sig(lqr->rms_error_deg)
           << "°, best SMC " << sig(best_smc) << "°; ";
      }
      c.holds = all && !ramps.empty();
      c.evidence = trim_separator(ev.str());
      finish(c, r, ramps, kSmcList);
      r.claims.push_back(c);
    }
    // 4. Energy rises with the attachment on the sine cases (every controller).
    {
      Claim c;
      c.id = "energy_rises_with_disk_on_sine";
      c.statement = "every controller uses more energy in " + case_list(sine_disk) + " (disk) than in " +
                    case_list(sine_none);
      c.profile = profile;
      bool all = true;
      std::ostringstream ev;
      // The sine cases in pairs: the n-th without the disk against the n-th with it.
      const std::size_t pairs = std::min(sine_none.size(), sine_disk.size());
      std::vector<std::string> used;
      for (std::size_t n = 0; n < pairs; ++n) {
        for (const auto k : controller_order(r)) {
          const Figures *no = find(r, profile, sine_none[n], k), *disk = find(r, profile, sine_disk[n], k);
          if (!no || !disk) continue;
          all = all && disk->energy_paper_j > no->energy_paper_j;
          ev << name_of(k) << ": " << sig(no->energy_paper_j) << " → " << sig(disk->energy_paper_j) << " J; ";
        }
        used.push_back(sine_none[n]);
        used.push_back(sine_disk[n]);
      }
      c.holds = all && pairs > 0;
      c.evidence = trim_separator(ev.str());
      finish(c, r, used, kSmcList);
      r.claims.push_back(c);
    }
  }
}

namespace {

/// A page as headings, paragraphs and tables, rendered to Markdown or to HTML.
struct Block {
  int level = 0;  // 0: table or paragraph; 1–3: heading
  std::string text, id;
  TextTable table;
  std::string css;
  bool is_table = false;
};

std::string to_markdown(const std::vector<Block>& blocks) {
  std::string out;
  for (const auto& b : blocks) {
    if (b.level > 0) out += (out.empty() ? "" : "\n") + std::string(std::size_t(b.level), '#') + " " + b.text + "\n";
    else if (b.is_table) out += "\n" + b.table.markdown();
    else out += "\n" + b.text + "\n";
  }
  return out;
}

std::string to_html(const std::vector<Block>& blocks) {
  std::string out;
  for (const auto& b : blocks) {
    const std::string id = b.id.empty() ? "" : " id=\"" + html_escape(b.id) + "\"";
    if (b.level > 0) {
      const std::string h = "h" + std::to_string(b.level);
      out += "<" + h + id + ">" + html_escape(b.text) + "</" + h + ">\n";
    } else if (b.is_table) {
      out += b.table.html(b.css);
    } else {
      out += "<p" + id + (b.css.empty() ? "" : " class=\"" + b.css + "\"") + ">" + html_escape(b.text) + "</p>\n";
    }
  }
  return out;
}

Block heading(int level, std::string text, std::string id = {}) {
  Block b;
  b.level = level;
  b.text = std::move(text);
  b.id = std::move(id);
  return b;
}
Block paragraph(std::string text, std::string css = {}, std::string id = {}) {
  Block b;
  b.text = std::move(text);
  b.id = std::move(id);
  b.css = std::move(css);
  return b;
}
Block table_block(TextTable t, std::string css = {}) {
  Block b;
  b.table = std::move(t);
  b.css = std::move(css);
  b.is_table = true;
  return b;
}

std::string difference(double ours, double paper) {
  return std::isfinite(ours) && std::isfinite(paper) ? (ours >= paper ? "+" : "") + sig(ours - paper) : "—";
}

/// The provenance table: one row per item of summary.json's "provenance".
void add_provenance(std::vector<Block>& page, const PaperReport& r) {
  page.push_back(heading(2, "Provenance", "provenance"));
  const auto& p = r.summary.value("provenance", nlohmann::json::object());
  TextTable t;
  t.header = {"item", "value"};
  for (auto it = p.begin(); it != p.end(); ++it)
    t.rows.push_back({it.key(), it->is_string() ? it->get<std::string>() : it->is_number() ? sig(it->get<double>())
                                                                                        : it->dump()});
  page.push_back(table_block(t, "provenance"));
}

/// The numbers the paper states (energy saving, the RMS bounds) beside ours, per profile.
void add_stated_numbers(std::vector<Block>& page, const PaperReport& r, const std::string& mark) {
  page.push_back(heading(2, "The paper's stated numbers beside ours" + mark, "stated"));
  TextTable t;
  t.header = {"quantity", "paper"};
  for (const std::string& p : kProfiles) {
    t.header.push_back("ours (" + p + ")");
    t.header.push_back("difference (" + p + ")");
  }
  auto row = [&](const std::string& label, const std::string& claim_id, const std::string& unit,
                 auto value_of) {
    std::vector<std::string> cells{label, ""};
    double paper = std::nan("");
    for (const std::string& p : kProfiles) {
      double ours = std::nan("");
      for (const auto& c : r.claims)
        if (c.id == claim_id && c.profile == p) std::tie(paper, ours) = value_of(c);
      cells.push_back(std::isfinite(ours) ? sig(ours) + " " + unit : "—");
      cells.push_back(difference(ours, paper));
    }
    cells[1] = std::isfinite(paper) ? plain(paper) + " " + unit : "—";
    t.rows.push_back(cells);
  };
  row("average energy saving, adaptive over fixed ρ", "adaptive_saves_energy", "%",
      [](const Claim& c) { return std::pair{c.paper_value, c.our_value}; });
  // The two accuracy bounds, each against our worst case of its kind.
  for (const auto& [label, ramp, bound] : {std::tuple{"adaptive-ρ RMS error, ramp cases (worst) ≤", true, kRampBoundDeg},
                                           std::tuple{"adaptive-ρ RMS error, sine cases (worst) ≤", false, kSineBoundDeg}}) {
    std::vector<std::string> cells{std::string(label) + " " + fixed(bound, 0) + "°", fixed(bound, 0) + " °"};
    for (const std::string& p : kProfiles) {
      double worst = std::nan("");
      for (const auto& id : cases_where(r, p, ramp ? is_ramp : is_sine))
        if (const Figures* f = find(r, p, id, kSmcAdaptive))
          worst = std::isnan(worst) ? f->rms_error_deg : std::max(worst, f->rms_error_deg);
      cells.push_back(std::isfinite(worst) ? sig(worst) + " °" : "—");
      cells.push_back(difference(worst, bound));
    }
    t.rows.push_back(cells);
  }
  page.push_back(paragraph("The paper's Tables 7–8 cells are not in the text we have; these are the numbers it states. "
                           "difference = ours − paper."));
  page.push_back(table_block(t, "stated"));
}

/// The claims table: each claim's verdict, numbers and estimator health.
void add_claims(std::vector<Block>& page, const PaperReport& r, const std::string& mark) {
  page.push_back(heading(2, "The paper's claims (docs/model.md §9)" + mark, "claims"));
  page.push_back(paragraph("\"…, but\": the numbers agree with the claim while the method it is about does not work "
                           "as the paper describes: a final estimate of Â or B̂ more than " +
                           plain(HealthBounds::estimate_error_pct) + " % from the truth, or a sliding mode controller "
                           "saturating on more than " + plain(HealthBounds::saturation_pct) +
                           " % of its samples (docs/reproduction.md, \"Estimator health\"). Every verdict is "
                           "at the paper's gains (Tables 1–3): docs/identify-and-tune.md, \"5. The energy claim at "
                           "each SMC's tuned best\", compares the two sliding mode controllers each tuned."));
  TextTable t;
  t.header = {"claim", "profile", "verdict", "paper", "ours", "difference", "estimator health", "numbers"};
  for (const auto& c : r.claims) {
    const std::string verdict = c.verdict == Verdict::holds_but ? std::string(kHoldsAtPaperGains) + ", but " + c.caveat
                                : c.verdict == Verdict::holds   ? std::string(kHoldsAtPaperGains)
                                                                : std::string(to_string(c.verdict));
    const bool stated = std::isfinite(c.paper_value);
    t.rows.push_back({c.statement, c.profile, verdict, stated ? plain(c.paper_value) + " " + c.unit : "—",
                      stated ? sig(c.our_value) + " " + c.unit : "—",
                      stated ? difference(c.our_value, c.paper_value) : "—", health_text(c.health), c.evidence});
    t.row_class.push_back(c.verdict == Verdict::holds ? "holds" : c.verdict == Verdict::holds_but ? "holds-but" : "fails");
  }
  page.push_back(table_block(t, "claims"));
}

/// Tables 7 and 8 and the further figures, one set per sensor profile.
void add_figure_tables(std::vector<Block>& page, const PaperReport& r, const std::string& mark) {
  page.push_back(heading(2, "Tables 7 and 8" + mark, "tables"));
  for (const std::string& profile : kProfiles) {
    page.push_back(heading(2, "Sensor profile `" + profile + "`"));
    const auto table = [&](const std::string& title, auto value) {
      TextTable t;
      t.header = {"controller"};
      for (const auto& e : paper_scenarios()) t.header.push_back("case " + case_label(e.id));
      for (const auto k : controller_order(r)) {
        std::vector<std::string> row{name_of(k)};
        for (const auto& e : paper_scenarios()) {
          const Figures* f = find(r, profile, e.id, k);
          row.push_back(f ? sig(value(*f)) : "—");
        }
        t.rows.push_back(row);
      }
      page.push_back(heading(3, title + " — `" + profile + "` sensor" + mark));
      page.push_back(table_block(t, "figures"));
    };
    table("Table 7: RMS error [deg]", [](const Figures& f) { return f.rms_error_deg; });
    table("Table 8: energy by Eq. 40 [J]", [](const Figures& f) { return f.energy_paper_j; });
    table("Table 8b: electrical energy ∫v·i dt [J]", [](const Figures& f) { return f.energy_electrical_j; });
    table("Max |error| [deg]", [](const Figures& f) { return f.max_abs_error_deg; });
    table("Samples in saturation [%]", [](const Figures& f) { return 100.0 * f.saturation_fraction; });
    table("Final B̂ error against the true B [%] (sliding mode only)",
          [](const Figures& f) { return f.has_estimates ? f.final_b_error_pct : std::nan(""); });
  }

}

}  // namespace

void render_paper_tables(PaperReport& r) {
  std::vector<Block> page;
  const std::string mark = shortened_mark(r);
  page.push_back(heading(1, "dcservo paper reproduction" + mark));
  page.push_back(paragraph("Simulated QUBE-Servo 2 (docs/model.md defaults, Ts = 1 ms), four controllers, the four cases "
                           "of Table 5. The paper's numbers come from hardware; these come from simulation."));
  if (r.shortened())
    page.push_back(paragraph("Shortened run: every case ran " + plain(r.duration_s) + " s instead of the scenario's " +
                                 plain(r.scenario_duration_s) + " s (--duration); the figures are not the paper's.",
                             "shortened", "shortened"));
  if (!r.plot_error.empty()) page.push_back(paragraph("Plotting failed: " + r.plot_error, "plot-error"));

  add_provenance(page, r);
  add_stated_numbers(page, r, mark);
  add_claims(page, r, mark);
  add_figure_tables(page, r, mark);
  r.tables_markdown = to_markdown(page);
  r.tables_html = to_html(page);
}

}  // namespace dcservo::io
