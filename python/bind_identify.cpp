// dcservo._dcservo: excitation, identification and tuning (docs/model.md §11–12)
// for dcservo.identify / excite / tune (python/dcservo/identify.py). Each
// returns the same data as the CLI's files: identification.json's object,
// plant.toml's text and fit.csv's columns; log.csv's columns and truth.json;
// tuning.json's object and tuned.toml's text. A bad log raises ValueError
// with the CLI's message; a bad scenario raises dcservo.ConfigError.
#include <fstream>
#include <sstream>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_interrupt.hpp"
#include "bind_options.hpp"
#include "dcservo/options/command_options.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/lab/motor_log.hpp"
#include "dcservo/lab/plant_summary.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/lab/tuning.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace dcservo::python {
namespace {


py::array_t<double> array(const std::vector<double>& v) { return py::array_t<double>(py::ssize_t(v.size()), v.data()); }

io::Scenario scenario_from(const std::string& arg, bool is_file, const std::string& source) {
  return is_file ? io::load_scenario_file(arg) : io::load_scenario_string(arg, source);
}

std::string read_text(const std::string& path) { return io::read_input_file(path, io::kScenarioInput); }

py::dict identify_log(const io::MotorLog& log, const io::IdentifyOptions& opt) {
  io::Identification id = io::identify(log, opt.fit);
  const MotorParameters<double> motor = io::identified_motor(id, opt.constants, &id.warnings);
  py::dict fit("t_s"_a = array(id.time_s), "angle_rad"_a = array(id.angle_rad),
               "simulated_angle_rad"_a = array(id.simulated_angle_rad),
               "simulated_velocity_rad_per_s"_a = array(id.simulated_velocity_rad_per_s),
               "filtered_velocity_rad_per_s"_a = array(id.filtered_velocity_rad_per_s));
  return py::dict("identification"_a = to_python(io::identification_json(id)), "plant_toml"_a = io::plant_toml(motor),
                  "fit"_a = fit);
}

io::IdentifyOptions identify_options(const py::dict& o) {
  return options_from_python<io::IdentifyOptions>(o, "identify").resolved();
}

}  // namespace

void bind_identify(py::module_& m) {
  // The log's columns (motor_log.hpp kLogColumns): LOG_COLUMNS their names in order,
  // _log_columns each one's name, unit ("count": integer encoder counts) and meaning.
  py::tuple names(io::kLogColumns.size()), columns(io::kLogColumns.size());
  for (std::size_t n = 0; n < io::kLogColumns.size(); ++n) {
    const io::MotorLogColumn& c = io::kLogColumns[n];
    names[n] = py::str(std::string(c.name));
    columns[n] = py::dict("name"_a = std::string(c.name), "unit"_a = std::string(c.unit),
                          "meaning"_a = std::string(c.meaning));
  }
  m.attr("LOG_COLUMNS") = names;
  m.attr("_log_columns") = columns;

  m.def(
      "_identify_file",
      [](const std::string& path, const py::dict& o) {
        try {
          const io::IdentifyOptions opt = identify_options(o);
          return identify_log(io::read_motor_log(path, opt.read), opt);
        } catch (const io::LogError& e) {
          throw py::value_error(e.what());
        }
      },
      "path"_a, "options"_a, "identification.json, plant.toml and fit.csv for a log file.");
  m.def(
      "_identify_csv",
      [](const std::string& text, const std::string& source, const py::dict& o) {
        const io::IdentifyOptions opt = identify_options(o);
        std::istringstream in(text);
        try {
          return identify_log(io::parse_motor_log(in, source, opt.read), opt);
        } catch (const io::LogError& e) {
          throw py::value_error(e.what());
        }
      },
      "text"_a, "source"_a, "options"_a, "Same, for the log's CSV text.");
  m.def(
      "_plant",
      [](const std::string& arg, bool is_file, const std::string& source) {
        const io::Scenario sc = scenario_from(arg, is_file, source);
        py::dict out = to_python(io::plant_summary_json(io::plant_summary(sc)));
        out["parameters"] = py::cast(sc.motor);
        out["nominal_parameters"] = py::cast(sc.nominal);
        return out;
      },
      "scenario"_a, "is_file"_a, "source"_a, "What the scenario's plant is (dcservo plant --json) and its MotorParameters.");
  m.def(
      "_excite",
      [](const std::string& arg, bool is_file, const std::string& source, const py::dict& o) {
        const auto e = options_from_python<io::ExcitationOptions>(o, "excite");
        const io::Scenario sc = scenario_from(arg, is_file, source);
        const io::MotorLog log = io::excite(sc, e);
        std::ostringstream csv;
        io::write_motor_log(csv, log);
        const io::FirstOrderTruth t = io::first_order_truth(sc.motor);
        return py::dict("csv"_a = csv.str(),
                        "truth"_a = py::dict("a_per_s"_a = t.a_per_s, "b_rad_per_s2_per_v"_a = t.b_rad_per_s2_per_v,
                                             "coulomb_rad_per_s2"_a = t.coulomb_rad_per_s2,
                                             "load_rad_per_s2"_a = t.load_rad_per_s2));
      },
      "scenario"_a, "is_file"_a, "source"_a, "options"_a, "log.csv's text and truth.json's values.");
  m.def(
      "_tune",
      [](const std::string& arg, bool is_file, const std::string& source, const std::vector<std::string>& against,
         const py::dict& o) {
        const auto t = options_from_python<io::TuningOptions>(o, "tune", io::options_of("tune").renamed);
        const std::string text = is_file ? read_text(arg) : arg;
        std::vector<io::Scenario> set{io::load_scenario_string(text, is_file ? arg : source)};
        for (const auto& p : against) set.push_back(io::load_scenario_file(p));
        const io::TuningResult r = interruptible([&] { return io::tune(set, t); });  // Ctrl-C: KeyboardInterrupt
        const bool ok = !r.any_infeasible();
        return py::dict("tuning"_a = to_python(io::tuning_json(r)),
                        "tuned_toml"_a = ok ? py::object(py::str(io::tuned_toml(set.front().toml_text, r))) : py::object(py::none()),
                        "feasible"_a = ok);
      },
      "scenario"_a, "is_file"_a, "source"_a, "against"_a, "options"_a, "tuning.json's object and tuned.toml's text.");
  m.def(
      "_option_fields",
      [](const std::string& command) {
        py::list out;
        for (const auto& t : io::options_of(command).options)
          out.append(py::dict("key"_a = t.key, "unit"_a = t.unit, "allowed"_a = t.allowed,
                              "default"_a = t.default_value, "meaning"_a = t.meaning));
        return out;
      },
      "command"_a, "The options of identify, tune or excite as their field list describes them (key, unit, allowed, default, meaning).");
  m.def(
      "_check_options",
      [](const std::string& command, const py::dict& o) {
        if (command == "identify") (void)identify_options(o);
        else if (command == "tune") (void)options_from_python<io::TuningOptions>(o, "tune", io::options_of("tune").renamed);
        else if (command == "excite") (void)options_from_python<io::ExcitationOptions>(o, "excite");
        else throw py::value_error("no options list for command '" + command + "'");
      },
      "command"_a, "options"_a, "Raises the ConfigError the command would raise for these options (nothing else runs).");
  m.def(
      "_renamed_options",
      [](const std::string& command) {
        py::dict out;
        for (const auto& r : io::options_of(command).renamed) out[py::str(std::string(r.old_key))] = std::string(r.new_key);
        return out;
      },
      "command"_a, "Old option name → new name for a command.");
}

}  // namespace dcservo::python
