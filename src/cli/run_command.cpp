// `dcservo run FILE --out DIR`: runs every controller of a scenario, prints
// the figures of merit, writes summary.json and one CSV per controller. Each
// CSV is streamed into the staging folder while its controller runs
// (csv_series.hpp): memory does not grow with the duration.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "dcservo/io/csv_series.hpp"
#include "dcservo/io/divergence_report.hpp"
#include "dcservo/io/interrupt.hpp"
#include "dcservo/io/progress.hpp"
#include "dcservo/io/results_writer.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/scenario_limits.hpp"
#include "dcservo/io/simulation.hpp"
#include "dcservo/io/figures_table.hpp"
#include "dcservo/io/text_table.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

std::string run_table(const ScenarioResult& r) {
  nlohmann::json controllers = nlohmann::json::array();
  for (const auto& c : r.controllers) controllers.push_back(controller_json(c));
  return figures_table(controllers).plain();
}

struct RunOptions {
  std::string scenario_path;
  std::filesystem::path out_dir = "results/run";
  bool quiet = false;
  bool wait = false;
  bool allow_divergence = false;
  std::uint64_t max_samples = kDefaultMaxSamples;
  std::string series = "csv";
};

}  // namespace

Command add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "Run a scenario file; write summary.json and one CSV per controller");
  run->add_option("FILE", options->scenario_path, "Scenario TOML file (see docs/scenario-keys.md)")->required();
  run->add_option("--out", options->out_dir, "Output folder, replaced as a whole (docs/scenario.md)")
      ->capture_default_str();
  run->add_flag("--quiet", options->quiet, "Print nothing on success, no progress line");
  run->add_flag("--wait", options->wait, "Wait while another run writes the same --out (default: refuse, status 2)");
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
              const Scenario sc = load_scenario_file(options->scenario_path);
              const bool series = options->series == "csv";
              OutputDirectory out(options->out_dir, {options->wait});  // refuses before the work
              ProgressLine progress("run", sc.controllers.size(), progress_wanted(options->quiet));
              ScenarioResult result;  // one controller at a time for the progress line
              result.scenario = sc;
              const RunPoll poll = [] { throw_if_interrupted(); };
              const std::vector<ReferenceSample<double>> table = reference_table<double>(sc);
              for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
                progress.status(sc.controllers[n].name);
                result.controllers.push_back(series ? run_controller_to_csv(out, sc, n, {}, poll, table)
                                                    : run_controller<double>(sc, n, false, poll, table));
                progress.advance();
              }
              progress.status("writing " + options->out_dir.string());
              out.write_text("summary.json", summary_json(result).dump(2) + "\n");
              out.commit();
              progress.finish();
              if (!options->quiet)
                std::cout << safe_text(sc.name) << "  (" << sc.duration_s << " s, Ts = " << sc.sample_time_s * 1e3
                          << " ms, sensor " << to_string(sc.sensor.model) << ")\n\n"
                          << run_table(result) << "\nwrote " << display_path(options->out_dir / "summary.json")
                          << (series ? " and " + std::to_string(result.controllers.size()) + " CSV file(s)" : std::string())
                          << "\n";
              return report_divergence(diverged_runs(result), options->allow_divergence, std::cerr);
            });
          }};
}

}  // namespace dcservo::cli
