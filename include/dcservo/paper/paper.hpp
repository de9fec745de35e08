// dcservo/paper/paper.hpp — `dcservo paper`: the paper's evaluation (Table 5
// cases × four controllers × the `ideal` and `encoder` sensor profiles, docs/model.md
// defaults), Tables 7–8, the claims of docs/model.md §9, and the figure set.
//
// Output folder layout (written atomically through OutputDirectory):
//   summary.json   {"scenario": {...}, "controllers": [... with "case", "profile"], "claims": [...], "diverged"}
//   tables.md      Tables 7 and 8 per profile, the claims with their numbers
//   tables.html    the same tables as an HTML fragment (embedded by report.html)
//   <profile>/<case>/<controller>.csv, <profile>/<case>/summary.json
//   <profile>/<case>/fig_*.png (drawn by python/dcservo/plot.py with matplotlib)
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dcservo/os/process.hpp"

#include <nlohmann/json.hpp>

#include "dcservo/run/divergence_report.hpp"
#include "dcservo/os/output_folder.hpp"
#include "dcservo/os/progress.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

struct EmbeddedScenario {
  const char* id;      // "case-1-1"
  const char* path;    // "scenarios/paper/case-1-1.toml"
  const char* text;    // the TOML
};
/// The paper cases: every scenarios/paper/*.toml, compiled in (src/CMakeLists.txt), in file name order.
/// Each file defines its case whole: plant and attachment, reference, controllers and their gains.
const std::vector<EmbeddedScenario>& paper_scenarios();
/// The sensor profiles every case runs under: each sensor model in turn ("ideal", "encoder"),
/// written over the case's [sensor] model.
[[nodiscard]] std::vector<std::string> paper_profiles();

struct PaperOptions {
  std::filesystem::path out = "results/paper";
  std::optional<double> duration_s;  // shorten every case (tests)
  bool plots = true;
  bool html = true;
  std::string python = kDefaultPython;
  bool quiet = false;  // the plotter prints nothing on success either
  bool wait = false;  // wait for another run's lock on `out` (output_folder.hpp)
  bool force = false;  // replace `out` even if it holds files its manifest does not list
  ProgressLine* progress = nullptr;  // if set: one step per case run, then "drawing figures"
};

struct PaperCaseResult {
  std::string case_id;
  std::string profile;  // "ideal" | "encoder"
  ScenarioResult result;
};

/// The numbers the paper states in its text (abstract and Section 5).
struct PaperStated {
  static constexpr double average_saving_pct = 18.72;  // energy saving of adaptive over fixed ρ, averaged over the cases
  static constexpr double ramp_rms_bound_deg = 2.0;    // adaptive-ρ RMS error on the ramp cases 1-x
  static constexpr double sine_rms_bound_deg = 5.0;    // adaptive-ρ RMS error on the sine cases 2-x
};

/// When the method a claim is about is "working as the paper describes"
/// (docs/reproduction.md, "Estimator health"): the final RLS estimates of every
/// sliding mode controller the claim uses are within `estimate_error_pct` of the
/// true A and B, and none saturates the voltage on more than `saturation_pct` of
/// its samples. Outside either bound a claim that holds reads "holds, but …".
struct HealthBounds {
  static constexpr double estimate_error_pct = 50.0;
  static constexpr double saturation_pct = 10.0;
};

enum class Verdict { holds, holds_but, fails };
/// The claims table's words for a claim that holds: what it checks is the paper's own gains.
inline constexpr const char* kHoldsAtPaperGains = "holds at the paper's gains";
[[nodiscard]] std::string_view to_string(Verdict v) noexcept;  // "holds", "holds, but", "does not hold"

/// The worst estimator figures over the sliding mode runs a claim uses.
struct EstimatorHealth {
  double a_error_pct = 0, b_error_pct = 0, saturation_pct = 0;  // worst final |Â−A|/A, |B̂−B|/B; saturated samples
  std::string b_where, saturation_where;                         // "smc-adaptive 2-2"
  double b_hat = 0, b_true = 0;                                  // at b_where
  [[nodiscard]] bool estimates_ok() const noexcept { return a_error_pct <= HealthBounds::estimate_error_pct && b_error_pct <= HealthBounds::estimate_error_pct; }
  [[nodiscard]] bool saturation_ok() const noexcept { return saturation_pct <= HealthBounds::saturation_pct; }
};

struct Claim {
  std::string id, statement, profile;
  bool holds = false;
  std::string evidence;
  Verdict verdict = Verdict::fails;
  EstimatorHealth health;
  std::string caveat;  // why "holds, but" (empty otherwise)
  /// The paper's stated number for this claim, ours, and ours − paper (NaN: the paper states none).
  std::string stated_quantity;
  double paper_value = std::numeric_limits<double>::quiet_NaN();
  double our_value = std::numeric_limits<double>::quiet_NaN();
  std::string unit;
};

struct PaperReport {
  std::vector<PaperCaseResult> cases;
  std::vector<Claim> claims;
  std::string tables_markdown;
  std::string tables_html;  // the same tables as an HTML fragment (report.html embeds it)
  nlohmann::json summary;
  double duration_s = 0;           // per case, as run
  double scenario_duration_s = 0;  // per case, as the scenario files say
  [[nodiscard]] bool shortened() const noexcept { return duration_s < scenario_duration_s; }
  std::string plot_error;          // non-empty: plotting failed, every other file is written
};

/// A shortened run's mark for every title (" — shortened run: 1 s of 10 s"; "" for a full run).
[[nodiscard]] std::string shortened_mark(const PaperReport& r);

/// The claims of docs/model.md §9 with verdicts, estimator health and the paper's numbers.
void evaluate_paper_claims(PaperReport& report);
/// tables_markdown and tables_html from the cases and claims.
void render_paper_tables(PaperReport& report);

/// Runs everything and returns the report. Without `series` nothing is
/// written and every case keeps its traces; with it each controller's CSV is
/// streamed into `series/<profile>/<case>/` as it runs (csv_series.hpp) and no trace is kept.
[[nodiscard]] PaperReport compute_paper(const PaperOptions& options, OutputDirectory* series = nullptr);
/// compute_paper streaming into options.out, then writes every other file there (plots via Python).
PaperReport run_paper(const PaperOptions& options);
/// The diverged controllers of every case, each "in <case> (sensor <profile>)" (divergence_report.hpp).
[[nodiscard]] std::vector<DivergedRun> diverged_runs(const PaperReport& r);

/// The folder holding the Python package dcservo (for `-m dcservo.plot`), in
/// this order: env DCSERVO_PYTHON_PATH; beside the running binary's install
/// prefix (`<prefix>/<python dir>`, found from /proc/self/exe); the build tree
/// (`<binary dir>/python`); the source tree. src/os/install_paths.cpp.
[[nodiscard]] std::filesystem::path python_package_dir();

}  // namespace dcservo::io
