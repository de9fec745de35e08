// python/bind_run.cpp — the scenario runner behind dcservo.run / dcservo.load:
// the same C++ as the CLI (load_scenario_*, run_scenario, controller_json), so
// the figures are identical to summary.json's.
#include <cmath>
#include <cstring>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_common.hpp"

#include "dcservo/os/provenance.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/run/run_warnings.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo::python {

// ---------------------------------------------------------------- JSON → Python
py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {  // a figure that is not a number: None, as null in summary.json
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(to_python(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    default: return py::none();
  }
}

namespace {

using namespace pybind11::literals;


py::array_t<double> to_array(const std::vector<double>& v) {
  py::array_t<double> a(py::ssize_t(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
  return a;
}

py::dict result_to_python(const dcservo::io::ScenarioResult& r) {
  py::list controllers;
  for (const auto& c : r.controllers) {
    py::dict signals;
    for (std::size_t n = 0; n < dcservo::kSignalNames.size(); ++n)  // the CSV's columns (docs/model.md §10)
      if (n != dcservo::kTerminalVoltageColumn || r.scenario.has_terminal_voltage())
        signals[py::str(std::string(dcservo::kSignalNames[n]))] = to_array(c.trace.columns[n]);
    controllers.append(py::dict("summary"_a = to_python(dcservo::io::controller_json(c)), "signals"_a = signals));
  }
  return py::dict("scenario"_a = to_python(dcservo::io::scenario_json(r.scenario)), "controllers"_a = controllers,
                  "provenance"_a = to_python(dcservo::io::provenance_json(r)),
                  "warnings"_a = to_python(dcservo::io::warnings_json(dcservo::io::run_warnings(r))));
}

// Runs without the GIL; every kPollSamples samples the poll takes the GIL and
// runs Python's signal handlers, so Ctrl-C stops the run with KeyboardInterrupt.
dcservo::io::ScenarioResult run_loaded(const dcservo::io::Scenario& sc) {
  struct Stop {};
  try {
    py::gil_scoped_release release;
    return dcservo::io::run_scenario(sc, true, [] {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw Stop{};
    });
  } catch (const Stop&) {
    throw py::error_already_set();  // the exception the signal handler raised
  }
}

/// What dcservo.linear needs of a loaded scenario: the plant's parameters and
/// the gains of its linear controllers (PID, LQR with the K solved at load).
py::dict linear_spec(const dcservo::io::Scenario& sc) {
  py::list controllers;
  for (const auto& c : sc.controllers) {
    py::dict d("name"_a = c.name, "type"_a = std::string(dcservo::io::to_string(c.type())));
    if (const auto* p = c.pid()) {
      d["kp"] = p->kp;
      d["ki"] = p->ki;
      d["kd"] = p->kd;
    } else if (const auto* l = c.lqr()) {
      d["gain"] = py::make_tuple(l->gains.gain[0], l->gains.gain[1]);
      d["nominal_a_per_s"] = l->gains.nominal_a_per_s;
      d["nominal_b_rad_per_s2_per_v"] = l->gains.nominal_b;
    }
    controllers.append(d);
  }
  const Compliance<double> compliance = sc.compliance();
  return py::dict("name"_a = sc.name, "plant"_a = py::cast(sc.motor), "sample_time_s"_a = sc.sample_time_s,
                  "controllers"_a = controllers,
                  "compliance"_a = compliance.active() ? py::cast(compliance) : py::object(py::none()));
}

}  // namespace

void bind_run(py::module_& m) {
  py::tuple names(kSignalNames.size());
  for (std::size_t n = 0; n < kSignalNames.size(); ++n) names[n] = py::str(std::string(kSignalNames[n]));
  m.attr("SIGNAL_NAMES") = names;

  // ---------------------------------------------------------------- runner
  m.def("_run_file", [](const std::string& path) { return result_to_python(run_loaded(io::load_scenario_file(path))); },
        "path"_a);
  m.def("_run_string",
        [](const std::string& text, const std::string& source) {
          return result_to_python(run_loaded(io::load_scenario_string(text, source)));
        },
        "text"_a, "source"_a);
  m.def("_check_file", [](const std::string& path) { return to_python(io::scenario_json(io::load_scenario_file(path))); },
        "path"_a);
  m.def("_check_string",
        [](const std::string& text, const std::string& source) {
          return to_python(io::scenario_json(io::load_scenario_string(text, source)));
        },
        "text"_a, "source"_a);
  m.def("_linear_file", [](const std::string& path) { return linear_spec(io::load_scenario_file(path)); }, "path"_a);
  m.def("_linear_string",
        [](const std::string& text, const std::string& source) {
          return linear_spec(io::load_scenario_string(text, source));
        },
        "text"_a, "source"_a);
  m.def("_resolved_text",
        [](const std::string& text, const std::string& source) { return io::load_scenario_string(text, source).toml_text; },
        "text"_a, "source"_a,
        "The scenario's text with `extends` resolved (the text itself when it extends nothing): it stands alone.");
}

}  // namespace dcservo::python
