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
#include "dcservo/io/config_error.hpp"
#include "dcservo/io/input_file.hpp"
#include "dcservo/io/excitation.hpp"
#include "dcservo/io/identification.hpp"
#include "dcservo/io/plant_summary.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/tuning.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace dcservo::python {
namespace {


py::array_t<double> array(const std::vector<double>& v) { return py::array_t<double>(py::ssize_t(v.size()), v.data()); }

template <typename T>
T get(const py::dict& d, const char* key, T fallback) {
  return d.contains(key) && !d[key].is_none() ? d[key].cast<T>() : fallback;
}

io::Scenario scenario_from(const std::string& arg, bool is_file, const std::string& source) {
  return is_file ? io::load_scenario_file(arg) : io::load_scenario_string(arg, source);
}

std::string read_text(const std::string& path) { return io::read_input_file(path, io::kScenarioInput); }

py::dict identify_log(const io::MotorLog& log, const py::dict& o) {
  io::IdentificationOptions opt;
  opt.holdout_fraction = get(o, "holdout_fraction", opt.holdout_fraction);
  io::PlantConstants k;
  k.resistance_ohm = get(o, "resistance_ohm", k.resistance_ohm);
  k.inductance_h = get(o, "inductance_h", k.inductance_h);
  k.torque_constant_nm_per_a = get(o, "torque_constant_nm_per_a", k.torque_constant_nm_per_a);
  k.backemf_constant_v_s_per_rad = get(o, "backemf_constant_v_s_per_rad", k.backemf_constant_v_s_per_rad);
  k.voltage_limit_v = get(o, "voltage_limit_v", k.voltage_limit_v);
  opt.electrical_time_constant_s = k.inductance_h / k.resistance_ohm;
  opt.backemf_constant_v_s_per_rad = k.backemf_constant_v_s_per_rad;
  io::Identification id = io::identify(log, opt);
  const MotorParameters<double> motor = io::identified_motor(id, k, &id.warnings);
  py::dict fit("t_s"_a = array(id.time_s), "angle_rad"_a = array(id.angle_rad),
               "simulated_angle_rad"_a = array(id.simulated_angle_rad),
               "simulated_velocity_rad_per_s"_a = array(id.simulated_velocity_rad_per_s),
               "filtered_velocity_rad_per_s"_a = array(id.filtered_velocity_rad_per_s));
  return py::dict("identification"_a = to_python(io::identification_json(id)), "plant_toml"_a = io::plant_toml(motor),
                  "fit"_a = fit);
}

io::LogReadOptions read_options(const py::dict& o) {
  io::LogReadOptions r;
  r.counts_per_rev = get(o, "counts_per_rev", r.counts_per_rev);
  r.voltage_limit_v = get(o, "voltage_limit_v", r.voltage_limit_v);
  return r;
}

}  // namespace

void bind_identify(py::module_& m) {
  m.def(
      "_identify_file",
      [](const std::string& path, const py::dict& o) {
        try {
          return identify_log(io::read_motor_log(path, read_options(o)), o);
        } catch (const io::LogError& e) {
          throw py::value_error(e.what());
        }
      },
      "path"_a, "options"_a, "identification.json, plant.toml and fit.csv for a log file.");
  m.def(
      "_identify_csv",
      [](const std::string& text, const std::string& source, const py::dict& o) {
        std::istringstream in(text);
        try {
          return identify_log(io::parse_motor_log(in, source, read_options(o)), o);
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
        const io::Scenario sc = scenario_from(arg, is_file, source);
        io::ExcitationOptions e;
        e.signal = get<std::string>(o, "signal", "prbs") == "multisine" ? io::ExcitationSignal::multisine
                                                                        : io::ExcitationSignal::prbs;
        e.duration_s = get(o, "duration_s", e.duration_s);
        e.amplitude_v = get(o, "amplitude_v", e.amplitude_v);
        e.bit_period_s = get(o, "bit_period_s", e.bit_period_s);
        e.angle_range_rad = get(o, "angle_range_rad", e.angle_range_rad);
        e.multisine_min_hz = get(o, "multisine_min_hz", e.multisine_min_hz);
        e.multisine_max_hz = get(o, "multisine_max_hz", e.multisine_max_hz);
        e.current_noise_a = get(o, "current_noise_a", e.current_noise_a);
        e.seed = get<std::uint64_t>(o, "seed", e.seed);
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
        const std::string text = is_file ? read_text(arg) : arg;
        std::vector<io::Scenario> set{io::load_scenario_string(text, is_file ? arg : source)};
        for (const auto& p : against) set.push_back(io::load_scenario_file(p));
        io::TuningOptions t;
        t.energy_weight = get(o, "energy_weight", t.energy_weight);
        t.max_saturation = get(o, "max_saturation", t.max_saturation);
        t.global_evaluations_per_gain = get(o, "global_evaluations", t.global_evaluations_per_gain);
        t.local_evaluations_per_gain = get(o, "local_evaluations", t.local_evaluations_per_gain);
        t.seed = get<std::uint64_t>(o, "seed", t.seed);
        t.jobs = get<unsigned>(o, "jobs", t.jobs);
        const io::TuningResult r = interruptible([&] { return io::tune(set, t); });  // Ctrl-C: KeyboardInterrupt
        const bool ok = !r.any_infeasible();
        return py::dict("tuning"_a = to_python(io::tuning_json(r)),
                        "tuned_toml"_a = ok ? py::object(py::str(io::tuned_toml(set.front().toml_text, r))) : py::object(py::none()),
                        "feasible"_a = ok);
      },
      "scenario"_a, "is_file"_a, "source"_a, "against"_a, "options"_a, "tuning.json's object and tuned.toml's text.");
}

}  // namespace dcservo::python
