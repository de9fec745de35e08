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
    t.rows.push_back({c.spec.name, std::string(to_string(c.spec.type)), significant(f.rms_error_deg),
                      significant(f.max_abs_error_deg), significant(f.energy_paper_j),
                      significant(f.energy_electrical_j), significant(100.0 * f.saturation_fraction),
                      std::to_string(f.fault_count)});
  }
  return t.plain();
}

struct RunOptions {
  std::string scenario_path;
  std::filesystem::path out_dir = "results/run";
  bool quiet = false;
};

}  // namespace

Command add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "Run a scenario file; write summary.json and one CSV per controller");
  run->add_option("FILE", options->scenario_path, "Scenario TOML file (see docs/scenario-keys.md)")->required();
  run->add_option("--out", options->out_dir, "Output folder (created or updated atomically)")->capture_default_str();
  run->add_flag("--quiet", options->quiet, "Print nothing on success");
  return {run, [options] {
            const Scenario sc = load_scenario_file(options->scenario_path);
            const ScenarioResult result = run_scenario(sc);
            OutputDirectory out(options->out_dir);
            write_scenario_result(out, result);
            out.commit();
            if (!options->quiet)
              std::cout << sc.name << "  (" << sc.duration_s << " s, Ts = " << sc.sample_time_s * 1e3
                        << " ms, sensor " << to_string(sc.sensor.model) << ")\n\n"
                        << figures_table(result) << "\nwrote " << (options->out_dir / "summary.json").string()
                        << " and " << result.controllers.size() << " CSV file(s)\n";
            return 0;
          }};
}

}  // namespace dcservo::cli
