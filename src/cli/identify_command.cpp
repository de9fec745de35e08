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

#include <fstream>

#include "command.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "options.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/run/results_writer.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

struct IdentifyCliOptions {
  std::string log_path;
  std::filesystem::path out_dir = "results/identify";
  IdentifyOptions options;
  FieldOptions<IdentifyOptions> fields;
  std::string scenario_path;
  bool plots = true;
  std::string python = kDefaultPython;
  bool quiet = false;
  bool force = false;
};

std::string pm(const IdentifiedValue& v) {
  char buf[96];
  if (v.identified && v.degenerate)
    std::snprintf(buf, sizeof buf, "%.6g (degenerate interval)", v.value);
  else if (v.identified)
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
  // The motor's constants: each from its option, else --scenario, else the log.json beside LOG, else
  // the qube-servo-2 defaults with a warning (docs/model.md §11).
  auto given = [cmd](std::string_view key) {
    std::string name = "--" + std::string(key);
    for (char& c : name) c = c == '_' ? '-' : c;
    const CLI::Option* option = cmd->get_option_no_throw(name);
    return option != nullptr && option->count() > 0;
  };
  cmd->add_option("--scenario", o->scenario_path, "Take the motor's constants, gear and encoder from this scenario");
  cmd->add_option("--duty-column", o->options.read.duty_column, "Read a signed PWM duty from this column instead of voltage_v");
  cmd->add_flag("!--no-plots", o->plots, "Do not draw fit.png");
  cmd->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  add_force_flag(cmd, o->force);
  return {cmd, [o, given] {
           return run_interruptible([&] {
            o->fields.finish();
            // Where the constants come from: options, --scenario, log.json, or assumed.
            PlantConstants from = o->options.constants;
            int counts = o->options.read.counts_per_rev;
            std::string origin;
            const std::filesystem::path beside = std::filesystem::path(o->log_path).replace_extension(".json");
            if (!o->scenario_path.empty()) {
              const Scenario sc = load_scenario_file(o->scenario_path);
              from = plant_constants(sc);
              counts = sc.counts_per_output_rev();
              origin = "scenario " + o->scenario_path;
            } else if (std::filesystem::exists(beside)) {
              try {
                from = plant_constants_from_json(nlohmann::json::parse(read_input_file(beside, kLogConstantsInput)), &counts);
              } catch (const std::exception& e) {
                std::cerr << "error: " << safe_text(beside.string()) << ": " << e.what() << "\n";
                return 2;
              }
              origin = beside.string();
            }
            auto pick = [&](const char* key, double& value, double source_value) {
              if (!given(key)) value = source_value;
            };
            if (!origin.empty()) {
              pick("voltage_limit_v", o->options.constants.voltage_limit_v, from.voltage_limit_v);
              pick("resistance_ohm", o->options.constants.resistance_ohm, from.resistance_ohm);
              pick("inductance_h", o->options.constants.inductance_h, from.inductance_h);
              pick("torque_constant_nm_per_a", o->options.constants.torque_constant_nm_per_a, from.torque_constant_nm_per_a);
              pick("backemf_constant_v_s_per_rad", o->options.constants.backemf_constant_v_s_per_rad, from.backemf_constant_v_s_per_rad);
              double c = o->options.read.counts_per_rev;
              pick("counts_per_rev", c, double(counts));
              o->options.read.counts_per_rev = int(c);
              o->options.constants.preset = from.preset;
              o->options.constants.drivetrain = from.drivetrain;
              o->options.constants.rotor_inertia_kgm2 = from.rotor_inertia_kgm2;
            }
            nlohmann::json assumed = nlohmann::json::object();
            if (origin.empty()) {
              const std::pair<const char*, double> values[] = {
                  {"counts_per_rev", double(o->options.read.counts_per_rev)}, {"voltage_limit_v", o->options.constants.voltage_limit_v},
                  {"resistance_ohm", o->options.constants.resistance_ohm}, {"inductance_h", o->options.constants.inductance_h},
                  {"torque_constant_nm_per_a", o->options.constants.torque_constant_nm_per_a},
                  {"backemf_constant_v_s_per_rad", o->options.constants.backemf_constant_v_s_per_rad}};
              for (const auto& [key, value] : values) {
                if (!given(key)) assumed[key] = std::string_view(key) == "counts_per_rev" ? nlohmann::json(int(value)) : nlohmann::json(value);
              }
              if (!assumed.empty())
                std::cerr << "warning: no --scenario and no " << safe_text(beside.string())
                          << ": assuming the qube-servo-2 constants " << assumed.dump()
                          << " (direct drive); identification.json lists them under assumed_defaults\n";
            }
            const IdentifyOptions opt = o->options.resolved();
            MotorLog log;
            try {
              log = read_motor_log(o->log_path, opt.read);
            } catch (const LogError& e) {
              std::cerr << "error: " << safe_text(e.what()) << "\n";
              return 2;
            }
            OutputDirectory out(o->out_dir, {false, o->force});  // refuses before the work
            Identification id;
            MotorParameters<double> motor;
            try {
              id = identify(log, opt.fit);
              motor = identified_motor(id, opt.constants, &id.warnings);
            } catch (const LogError& e) {  // non-finite estimates, no finite inertia: nothing written
              std::cerr << "error: " << safe_text(o->log_path) << ": " << safe_text(e.what()) << "\n";
              return 2;
            }
            nlohmann::json ij = identification_json(id);
            ij["assumed_defaults"] = assumed;
            ij["constants_from"] = origin.empty() ? nlohmann::json(nullptr) : nlohmann::json(origin);
            out.write_text("identification.json", ij.dump(2) + "\n");
            out.write_text("plant.toml", plant_toml(motor, opt.constants));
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
           });
          }};
}

}  // namespace dcservo::cli
