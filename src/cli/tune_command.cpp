// `dcservo tune SCENARIO --out D [--energy-weight W] [--against S ...]`
// (docs/model.md §12): tunes every controller's gains (tuning.hpp) and writes
// D/tuned.toml (the scenario with the tuned gains, reloaded through the
// scenario loader before it is written), D/tuning.json, D/pareto.csv and
// D/pareto.png. A progress line goes to stderr when it is a terminal. If a
// controller finds no feasible gains (every run diverges or saturates more
// than allowed), the gains tried are listed on stderr, nothing is written,
// and the exit status is 3.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "command.hpp"
#include "options.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/parallel_for.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/text_table.hpp"
#include "dcservo/lab/tuning.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

struct TuneCliOptions {
  std::string scenario_path;
  std::vector<std::string> against;
  std::filesystem::path out_dir = "results/tune";
  TuningOptions tuning;
  FieldOptions<TuningOptions> fields;
  bool plots = true;
  std::string python = kDefaultPython;
  bool quiet = false;
  bool force = false;
};

std::string read_text(const std::string& path) { return read_input_file(path, kScenarioInput); }

std::string gains_text(const ControllerTuning& c, const std::vector<double>& g) {
  std::ostringstream s;
  s.precision(5);
  for (std::size_t i = 0; i < g.size(); ++i) s << (i ? ", " : "") << c.bounds[i].name << " = " << g[i];
  return s.str();
}

}  // namespace

Command add_tune_command(CLI::App& app) {
  auto o = std::make_shared<TuneCliOptions>();
  auto* cmd = app.add_subcommand("tune", "Tune every controller's gains for rms error + W·energy over a scenario set");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file whose controllers are tuned")->required();
  cmd->add_option("--against", o->against, "More scenarios (motors, loads, sensors) the mean runs over");
  cmd->add_option("--out", o->out_dir, "Output folder: tuned.toml, tuning.json, pareto.csv, pareto.png")->capture_default_str();
  o->fields.bind(cmd, o->tuning, "tune", io::options_of("tune").renamed);
  cmd->add_flag("!--no-plots", o->plots, "Do not draw pareto.png");
  cmd->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  add_force_flag(cmd, o->force);
  return {cmd, [o] {
           return run_interruptible([&] {
            o->fields.finish();
            const std::string text = read_text(o->scenario_path);
            std::vector<Scenario> set{load_scenario_string(text, o->scenario_path)};
            for (const auto& path : o->against) set.push_back(load_scenario_file(path));
            check_jobs(o->tuning.jobs, "--jobs");
            OutputDirectory out(o->out_dir, {false, o->force});  // refuses before the work
            const auto start = std::chrono::steady_clock::now();
            if (isatty(STDERR_FILENO) && !o->quiet)
              o->tuning.progress = [start, last = -1.0](int done, int planned) mutable {
                const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                if (t - last < 0.2 && done < planned) return;
                last = t;
                std::fprintf(stderr, "\r[tune] %d/%d evaluations, %.1f s", done, planned, t);
                std::fflush(stderr);
              };
            const TuningResult result = tune(set, o->tuning);
            if (o->tuning.progress) std::fprintf(stderr, "\n");
            if (result.any_infeasible()) {
              for (const auto& c : result.controllers) {
                if (c.tuned.feasible) continue;
                std::cerr << "error: controller '" << c.name << "': no gains gave finite runs with saturation ≤ "
                          << o->tuning.max_saturation << " over " << set.size() << " scenario(s); tried "
                          << c.tried.size() << " gain sets, e.g.:\n";
                for (std::size_t i = 0; i < c.tried.size(); i += std::max<std::size_t>(1, c.tried.size() / 10))
                  std::cerr << "  " << gains_text(c, c.tried[i].gains) << "  (saturation " << c.tried[i].saturation_fraction
                            << ")\n";
              }
              std::cerr << "nothing written\n";
              return 3;
            }
            const std::string tuned = tuned_toml(set.front().toml_text, result);  // resolved if it extends a base
            (void)load_scenario_string(tuned, (o->out_dir / "tuned.toml").string());  // the normal loader accepts it
            out.write_text("tuned.toml", tuned);
            out.write_text("tuning.json", tuning_json(result).dump(2) + "\n");
            out.write_text("pareto.csv", pareto_csv(result));
            bool plotted = false;
            if (o->plots) {
              plotted = run_python_module(o->python, "dcservo.plot_identify", {"pareto", out.staging().string()}) == 0;
              if (!plotted)
                std::cerr << "warning: plotting failed (" << safe_text(o->python) << " -m dcservo.plot_identify pareto); pareto.csv holds the data\n";
            }
            out.commit();
            print_warnings(gain_bound_warnings(result), std::cerr);
            if (!o->quiet) {
              for (const auto& c : result.controllers) {
                const std::string before =
                    c.initial.feasible ? significant(c.initial.objective, 4)
                                       : "infeasible (saturation " + significant(100.0 * c.initial.saturation_fraction) + " %)";
                const double reduction = c.objective_reduction_pct();
                const std::string change = std::isfinite(reduction) ? " (" + significant(reduction) + " % lower)" : "";
                std::printf("%-14s J %s -> %s%s%s  %s\n", c.name.c_str(), before.c_str(),
                            significant(c.tuned.objective, 4).c_str(), change.c_str(),
                            c.kept_input ? " kept the input" : "", gains_text(c, c.tuned.gains).c_str());
              }
              std::printf("%.1f s on %u thread(s); wrote %s, tuning.json, pareto.csv%s\n", result.wall_time_s,
                          result.threads, (o->out_dir / "tuned.toml").string().c_str(), plotted ? ", pareto.png" : "");
            }
            return 0;
           });
          }};
}

}  // namespace dcservo::cli
