// dcservo — command-line tool: run scenarios, reproduce the paper, list keys.
// Exit status: 0 success, 2 bad configuration or usage, 1 any other failure.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "dcservo/io/config_error.hpp"
#include "dcservo/io/paper.hpp"
#include "dcservo/io/results_writer.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "dcservo/io/text_table.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dcservo: adaptive position control of DC motors (RLS + self-tuning sliding mode), simulated"};
  app.set_version_flag("--version", DCSERVO_VERSION);
  app.require_subcommand(1);

  std::string scenario_path;
  std::filesystem::path out_dir = "results/run";
  bool quiet = false;
  auto* run = app.add_subcommand("run", "Run a scenario file; write summary.json and one CSV per controller");
  run->add_option("FILE", scenario_path, "Scenario TOML file (see docs/scenario-keys.md)")->required();
  run->add_option("--out", out_dir, "Output folder (created or updated atomically)")->capture_default_str();
  run->add_flag("--quiet", quiet, "Print nothing on success");

  PaperOptions paper_options;
  double paper_duration = 0.0;
  bool no_plots = false, no_html = false;
  auto* paper = app.add_subcommand("paper", "Reproduce the paper: Tables 7-8, the claims and Figs. 8-35 for both sensor profiles");
  paper->add_option("--out", paper_options.out, "Output folder")->capture_default_str();
  paper->add_option("--duration", paper_duration, "Shorten every case to this many seconds (default: the scenario's 10 s)")
      ->check(CLI::PositiveNumber);
  paper->add_flag("--no-plots", no_plots, "Skip the figures (no Python needed)");
  paper->add_flag("--no-html", no_html, "Skip report.html");
  paper->add_option("--python", paper_options.python, "Python interpreter with matplotlib")->capture_default_str();

  bool markdown = true;
  auto* keys = app.add_subcommand("keys", "Print every scenario key with its range and default (Markdown)");
  keys->add_flag("--markdown,!--no-markdown", markdown, "Markdown output");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*run) {
      const Scenario sc = load_scenario_file(scenario_path);
      const ScenarioResult result = run_scenario(sc);
      OutputDirectory out(out_dir);
      write_scenario_result(out, result);
      out.commit();
      if (!quiet)
        std::cout << sc.name << "  (" << sc.duration_s << " s, Ts = " << sc.sample_time_s * 1e3 << " ms, sensor "
                  << to_string(sc.sensor.model) << ")\n\n"
                  << figures_table(result) << "\nwrote " << (out_dir / "summary.json").string() << " and "
                  << result.controllers.size() << " CSV file(s)\n";
    } else if (*paper) {
      if (paper_duration > 0) paper_options.duration_s = paper_duration;
      paper_options.plots = !no_plots;
      paper_options.html = !no_html;
      const PaperReport report = run_paper(paper_options);
      std::cout << report.tables_markdown << "\nwrote " << paper_options.out.string() << "/ (tables.md, summary.json, "
                << (paper_options.plots ? "figures, " : "") << "CSVs)\n";
    } else if (*keys) {
      std::cout << schema_markdown();
    }
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
