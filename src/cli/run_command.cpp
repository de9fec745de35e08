// `dcservo run FILE... --out DIR`: runs every controller of a scenario, prints
// the figures of merit, writes summary.json and one CSV per controller. Each
// CSV is streamed into the staging folder while its controller runs
// (csv_series.hpp): memory does not grow with the duration.
// With several files, every file is loaded and checked before any run, and
// DIR/<file stem>/ holds each scenario's results (folders must differ): one
// process for a batch of scenarios (docs/scenario.md, "Several scenarios").
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/run/csv_series.hpp"
#include "dcservo/run/divergence_report.hpp"
#include "dcservo/run/run_warnings.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/progress.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_limits.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/run/figures_table.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

std::string run_table(const ScenarioResult& r) {
  nlohmann::json controllers = nlohmann::json::array();
  for (const auto& c : r.controllers) controllers.push_back(controller_json(c));
  return figures_table(controllers).plain();
}

struct RunOptions {
  std::vector<std::string> scenario_paths;
  std::filesystem::path out_dir = "results/run";
  bool quiet = false;
  bool wait = false;
  bool force = false;
  bool allow_divergence = false;
  std::uint64_t max_samples = kDefaultMaxSamples;
  std::string series = "csv";
};

/// The folder of FILE's results inside --out when several files run: its
/// stem mapped as controller names are to CSV names (file_slug).
std::filesystem::path result_folder(const std::string& path) {
  return file_slug(std::filesystem::path(path).stem().string());
}

/// Loads and checks every file before any run; with several, their result
/// folders must differ, compared ignoring case (case-insensitive file systems).
std::vector<Scenario> load_scenarios(const std::vector<std::string>& paths) {
  std::map<std::string, std::string> seen;  // folder, lower case → the file that has it
  std::vector<Scenario> out;
  for (const auto& path : paths) {
    if (paths.size() > 1) {
      const std::string folder = result_folder(path).string();
      const auto [first, fresh] = seen.emplace(case_folded_file_name(folder), path);
      if (!fresh)
        throw ConfigError(path, 0, 0, "",
                          "would write its results to the folder '" + safe_text(folder) + "' as " +
                              safe_text(first->second) +
                              " does (allowed: files whose stems differ after mapping to folder names: " + kFileNameRule + ")");
    }
    out.push_back(load_scenario_file(path));
  }
  return out;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "Run scenario files; write summary.json and one CSV per controller");
  run->add_option("FILE", options->scenario_paths,
                  "Scenario TOML file(s) (see docs/scenario-keys.md); with several, DIR/<file stem>/ holds each one's results")
      ->required();
  run->add_option("--out", options->out_dir, "Output folder, replaced as a whole (docs/scenario.md)")
      ->capture_default_str();
  run->add_flag("--quiet", options->quiet, "Print nothing on success, no progress line");
  run->add_flag("--wait", options->wait, "Wait while another run writes the same --out (default: refuse, status 2)");
  add_force_flag(run, options->force);
  run->add_flag("--allow-divergence", options->allow_divergence, "Exit 0 even when a run diverges (default: status 3)");
  run->add_option("--max-samples", options->max_samples,
                  "Refuse runs with more samples × controllers than this (bounds the CSVs on disk)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  run->add_option("--series", options->series, "Time series: csv (one CSV per controller) or none (summary.json only)")
      ->check(CLI::IsMember({"csv", "none"}))
      ->capture_default_str();
  return {run, [options] {
            return run_interruptible([&] {
              set_max_samples(options->max_samples);
              const std::vector<Scenario> scenarios = load_scenarios(options->scenario_paths);
              const bool series = options->series == "csv";
              const bool several = scenarios.size() > 1;
              OutputDirectory out(options->out_dir, {options->wait, options->force});  // refuses before the work
              std::size_t runs = 0;
              for (const auto& sc : scenarios) runs += sc.controllers.size();
              ProgressLine progress("run", runs, progress_wanted(options->quiet));
              const RunPoll poll = [] { throw_if_interrupted(); };
              std::vector<ScenarioResult> results;
              for (std::size_t f = 0; f < scenarios.size(); ++f) {
                const Scenario& sc = scenarios[f];
                const std::filesystem::path prefix = several ? result_folder(options->scenario_paths[f]) : "";
                ScenarioResult result;  // one controller at a time for the progress line
                result.scenario = sc;
                const std::vector<ReferenceSample<double>> table = reference_table<double>(sc);
                for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
                  progress.status(sc.controllers[n].name);
                  result.controllers.push_back(series ? run_controller_to_csv(out, sc, n, prefix, poll, table)
                                                      : run_controller<double>(sc, n, false, poll, table));
                  progress.advance();
                }
                out.write_text(prefix / "summary.json", summary_json(result).dump(2) + "\n");
                results.push_back(std::move(result));
              }
              progress.status("writing " + options->out_dir.string());
              out.commit();
              progress.finish();
              std::vector<DivergedRun> all_diverged;
              for (std::size_t f = 0; f < results.size(); ++f) {
                const auto& result = results[f];
                const std::filesystem::path folder =
                    several ? options->out_dir / result_folder(options->scenario_paths[f]) : options->out_dir;
                if (!options->quiet)
                  std::cout << (f > 0 ? "\n" : "") << safe_text(result.scenario.name) << "  ("
                            << result.scenario.duration_s << " s, Ts = " << result.scenario.sample_time_s * 1e3
                            << " ms, sensor " << to_string(result.scenario.sensor.model) << ")\n\n"
                            << run_table(result) << "\nwrote " << display_path(folder / "summary.json")
                            << (series ? " and " + std::to_string(result.controllers.size()) + " CSV file(s)"
                                       : std::string())
                            << "\n";
                print_warnings(run_warnings(result), std::cerr, several ? " in " + options->scenario_paths[f] : "");
                for (auto& d : diverged_runs(result, several ? " in " + options->scenario_paths[f] : ""))
                  all_diverged.push_back(std::move(d));
              }
              return report_divergence(all_diverged, options->allow_divergence, std::cerr);
            });
          }};
}

}  // namespace dcservo::cli
