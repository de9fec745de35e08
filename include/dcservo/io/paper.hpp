// dcservo/io/paper.hpp — `dcservo paper`: the paper's evaluation (Table 5
// cases × four controllers × the `ideal` and `encoder` sensor profiles, docs/model.md
// defaults), Tables 7–8, the claims of docs/model.md §9, and the figure set.
//
// Output folder layout (written atomically through OutputDirectory):
//   summary.json   {"scenario": {...}, "controllers": [... with "case", "profile"], "claims": [...]}
//   tables.md      Tables 7 and 8 per profile, the claims with their numbers
//   <profile>/<case>/<controller>.csv, <profile>/<case>/summary.json
//   <profile>/<case>/fig_*.png (drawn by python/dcservo/plot.py with matplotlib)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/io/progress.hpp"
#include "dcservo/io/simulation.hpp"

namespace dcservo::io {

struct EmbeddedScenario {
  const char* id;      // "case-1-1"
  const char* path;    // "scenarios/paper/case-1-1.toml"
  const char* text;    // the TOML
};
/// The four paper cases, compiled in from scenarios/paper/.
const std::vector<EmbeddedScenario>& paper_scenarios();

struct PaperOptions {
  std::filesystem::path out = "results/paper";
  std::optional<double> duration_s;  // shorten every case (tests)
  bool plots = true;
  bool html = true;
  std::string python = "/usr/bin/python3";
  bool wait = false;  // wait for another run's lock on `out` (output_folder.hpp)
  ProgressLine* progress = nullptr;  // if set: one step per case run, then "drawing figures"
};

struct PaperCaseResult {
  std::string case_id;
  std::string profile;  // "ideal" | "encoder"
  ScenarioResult result;
};

struct Claim {
  std::string id, statement, profile;
  bool holds = false;
  std::string evidence;
};

struct PaperReport {
  std::vector<PaperCaseResult> cases;
  std::vector<Claim> claims;
  std::string tables_markdown;
  nlohmann::json summary;
};

/// Runs everything and returns the report without writing files.
[[nodiscard]] PaperReport compute_paper(const PaperOptions& options);
/// compute_paper, then writes every file into options.out (plots via Python).
PaperReport run_paper(const PaperOptions& options);

/// The folder holding the Python package dcservo (for `-m dcservo.plot`), in
/// this order: env DCSERVO_PYTHON_PATH; beside the running binary's install
/// prefix (<prefix>/<python dir>, found from /proc/self/exe); the build tree
/// (<binary dir>/python); the source tree. src/install_paths.cpp.
[[nodiscard]] std::filesystem::path python_package_dir();

}  // namespace dcservo::io
