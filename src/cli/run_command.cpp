// `dcservo run FILE --out DIR`: runs every controller of a scenario, prints
// the figures of merit, writes summary.json and one CSV per controller.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "dcservo/io/results_writer.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/simulation.hpp"
#include "dcservo/io/text_table.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

std::string figures_table(const ScenarioResult& r) {
  TextTable t;
  t.header = {"controller", "type", "rms_error_deg", "max_abs_error_deg", "energy_paper_j", "energy_electrical_j",
              "saturation_%", "faults"};
  for (const auto& c : r.controllers) {
    const auto& f = c.figures;
    t.rows.push_back({c.spec.name, std::string(to_string(c.spec.type)), fixed(f.rms_error_deg, 3),
                      fixed(f.max_abs_error_deg, 3), fixed(f.energy_paper_j, 3), fixed(f.energy_electrical_j, 3),
                      fixed(100.0 * f.saturation_fraction, 1), std::to_string(f.fault_count)});
  }
  return t.plain();
}

struct RunOptions {
  std::string scenario_path;
  std::filesystem::path out_dir = "results/run";
  bool quiet = false;
  std::string series = "csv";
};

}  // namespace

Command add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "Run a scenario file; write summary.json and one CSV per controller");
  run->add_option("FILE", options->scenario_path, "Scenario TOML file (see docs/scenario-keys.md)")->required();
  run->add_option("--out", options->out_dir, "Output folder (created or updated atomically)")->capture_default_str();
  run->add_flag("--quiet", options->quiet, "Print nothing on success");
  run->add_option("--series", options->series, "Time series: csv (one CSV per controller) or none (summary.json only)")
      ->check(CLI::IsMember({"csv", "none"}))
      ->capture_default_str();
  return {run, [options] {
            const Scenario sc = load_scenario_file(options->scenario_path);
            const bool series = options->series == "csv";
            const ScenarioResult result = run_scenario(sc, series);
            OutputDirectory out(options->out_dir);
            if (series) write_scenario_result(out, result);
            else out.write_text("summary.json", summary_json(result).dump(2) + "\n");
            out.commit();
            if (!options->quiet)
              std::cout << sc.name << "  (" << sc.duration_s << " s, Ts = " << sc.sample_time_s * 1e3
                        << " ms, sensor " << to_string(sc.sensor.model) << ")\n\n"
                        << figures_table(result) << "\nwrote " << (options->out_dir / "summary.json").string()
                        << (series ? " and " + std::to_string(result.controllers.size()) + " CSV file(s)" : std::string()) << "\n";
            return 0;
          }};
}

}  // namespace dcservo::cli
