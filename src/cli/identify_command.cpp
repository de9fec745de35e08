// `dcservo identify LOG --out D` (docs/model.md §11): fits A, B, Coulomb C and
// load d to a log and writes D/identification.json, D/plant.toml, D/fit.csv
// and D/fit.png (drawn by python/dcservo/plot_identify.py; if plotting fails
// the data files are still written and the failure is reported). A log that
// cannot be used exits with 2, names the row or column, and writes nothing.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "options.hpp"
#include "dcservo/io/process.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/identification.hpp"
#include "dcservo/io/paper.hpp"
#include "dcservo/io/results_writer.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

struct IdentifyCliOptions {
  std::string log_path;
  std::filesystem::path out_dir = "results/identify";
  IdentifyOptions options;
  FieldOptions<IdentifyOptions> fields;
  bool plots = true;
  std::string python = kDefaultPython;
  bool quiet = false;
};

std::string pm(const IdentifiedValue& v) {
  char buf[96];
  if (v.identified)
    std::snprintf(buf, sizeof buf, "%.6g ± %.2g", v.value, v.ci95);
  else
    std::snprintf(buf, sizeof buf, "%.6g (not identifiable)", v.value);
  return buf;
}

}  // namespace

Command add_identify_command(CLI::App& app) {
  auto o = std::make_shared<IdentifyCliOptions>();
  auto* cmd = app.add_subcommand("identify", "Fit A, B, Coulomb friction and load to a logged run; write a [plant] table");
  cmd->add_option("LOG", o->log_path, "Log CSV: t_s, voltage_v, encoder_counts or angle_rad [, current_a]")->required();
  cmd->add_option("--out", o->out_dir, "Output folder: identification.json, plant.toml, fit.csv, fit.png")->capture_default_str();
  o->fields.bind(cmd, o->options, "identify");
  cmd->add_flag("!--no-plots", o->plots, "Do not draw fit.png");
  cmd->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  return {cmd, [o] {
            o->fields.finish();
            const IdentifyOptions opt = o->options.resolved();
            MotorLog log;
            try {
              log = read_motor_log(o->log_path, opt.read);
            } catch (const LogError& e) {
              std::cerr << "error: " << e.what() << "\n";
              return 2;
            }
            Identification id = identify(log, opt.fit);
            const MotorParameters<double> motor = identified_motor(id, opt.constants, &id.warnings);
            OutputDirectory out(o->out_dir);
            out.write_text("identification.json", identification_json(id).dump(2) + "\n");
            out.write_text("plant.toml", plant_toml(motor));
            out.write_text("fit.csv", fit_csv(id));
            bool plotted = false;
            if (o->plots) {
              plotted = run_python_module(o->python, "dcservo.plot_identify", {"fit", out.staging().string()}) == 0;
              if (!plotted)
                std::cerr << "warning: plotting failed (" << safe_text(o->python) << " -m dcservo.plot_identify fit"
                          << "); fit.csv holds the data, install python3-matplotlib for fit.png\n";
            }
            out.commit();
            if (!o->quiet) {
              std::cout << "A = " << pm(id.a_per_s) << " 1/s\nB = " << pm(id.b_rad_per_s2_per_v)
                        << " rad/s²/V\nC = " << pm(id.coulomb_rad_per_s2) << " rad/s² (Coulomb)\nd = "
                        << pm(id.load_rad_per_s2) << " rad/s² (load)\nfit on the held-out "
                        << std::lround(100 * opt.fit.holdout_fraction) << " %: " << id.fit_percent << " %\n";
              for (const auto& w : id.warnings) std::cout << "warning: " << w << "\n";
              std::cout << "wrote " << (o->out_dir / "identification.json").string() << ", plant.toml, fit.csv"
                        << (plotted ? ", fit.png" : "") << "\n";
            }
            return 0;
          }};
}

}  // namespace dcservo::cli
