// dcservo._dcservo: the pieces notebooks and the report need from the edge —
// the one table formatter (text_table.hpp) and any controller of the scenario
// schema as a step-level object (a PID or LQR as Controller; the smc-* types,
// both estimator methods, as bind_controllers.cpp's SlidingModeController).
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_common.hpp"
#include "dcservo/controller.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/run/figures_table.hpp"
#include "dcservo/run/text_table.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace dcservo::python {

namespace {

/// A PID or LQR built from scenario keys, with the spec it came from (a sliding
/// mode type is a SlidingModeController, with its estimator's properties).
struct StepController {
  io::ControllerSpec spec;
  AnyController<double> controller;
};

/// A table in one of the formats of text_table.hpp.
std::string render(const io::TextTable& t, const std::string& format, const std::string& css_class) {
  if (format == "html") return t.html(css_class);
  if (format == "markdown") return t.markdown();
  if (format == "text") return t.plain();
  throw py::value_error("format '" + format + "' (allowed: text, markdown, html)");
}

}  // namespace

void bind_notebook(py::module_& m) {
  m.def("_format_number", &io::significant, "value"_a, "digits"_a = 3,
        "value with `digits` significant figures, the rule of every dcservo table (text_table.hpp).");
  m.def(
      "_table",
      [](std::vector<std::string> header, std::vector<std::vector<std::string>> rows, const std::string& format,
         const std::string& css_class) {
        io::TextTable t;
        t.header = std::move(header);
        t.rows = std::move(rows);
        return render(t, format, css_class);
      },
      "header"_a, "rows"_a, "format"_a = "text", "css_class"_a = "",
      "The cells as an aligned text, Markdown or HTML table (the C++ formatter of the CLI and report).");

  m.def(
      "_figures_table",
      [](const std::vector<py::dict>& summaries, const std::string& format, const std::string& css_class) {
        // By hand, not through JSON text: ±inf figures stay numbers (JSON has no infinity).
        nlohmann::json controllers = nlohmann::json::array();
        for (const py::dict& d : summaries) {
          nlohmann::json c = nlohmann::json::object();
          for (const auto& [key, value] : d) {
            const std::string k = py::str(key);
            if (value.is_none()) c[k] = nullptr;
            else if (py::isinstance<py::bool_>(value)) c[k] = value.cast<bool>();
            else if (py::isinstance<py::int_>(value)) c[k] = value.cast<long long>();
            else if (py::isinstance<py::float_>(value)) c[k] = value.cast<double>();
            else c[k] = std::string(py::str(value));
          }
          controllers.push_back(std::move(c));
        }
        const io::TextTable t = io::figures_table(controllers);
        return render(t, format, css_class);
      },
      "summaries"_a, "format"_a = "text", "css_class"_a = "",
      "The run table of `dcservo run` (figures_table.hpp) from controller summaries ({name, type, ...figures}).");

  const auto step_controller_update = [](StepController& c, const Measurement<double>& meas,
                                         const ReferenceSample<double>& ref, double previous_voltage_v,
                                         double sample_time_s, double voltage_limit_v) {
    if (!(voltage_limit_v > 0.0)) bad("voltage_limit_v = " + num(voltage_limit_v) + " (allowed: number in (0, inf])");
    return c.controller.update(ControlInput<double>{meas, ref, previous_voltage_v, sample_time_s, voltage_limit_v});
  };
  static const std::string signals_doc =
      "Internal signals of the last update " + signals_dict_keys() + " (NaN: not defined for this controller).";
  py::class_<StepController> controller(m, "Controller",
                             "A PID or LQR of the scenario schema, stepped one sample at a time (no estimator: "
                             "estimate, d_hat_rad_per_s2 and robust_counters are SlidingModeController's). Build it "
                             "with dcservo.controller(), which gives a SlidingModeController for the smc-* types.");
  controller.def("update", step_controller_update, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0,
           "sample_time_s"_a = 1e-3, "voltage_limit_v"_a = std::numeric_limits<double>::infinity(),
           "One sample k: v_cmd(k) [V] from θ_m [rad], ω_m [rad/s], the reference at t_k, the voltage v(k−1) [V] "
           "applied over the last period, Ts [s] and the voltage limit V_max in force (+inf: none; PID's "
           "anti-windup reads it), as the core classes' update. Clamp the result yourself (limit_voltage).")
      .def("step", step_controller_update, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0,
           "sample_time_s"_a = 1e-3, "voltage_limit_v"_a = std::numeric_limits<double>::infinity(), "Same as update.")
      .def_property_readonly("e1_rad", [](const StepController& c) { return c.controller.signals().e1_rad; },
                             "e₁ = θ_d − θ_m [rad] of the last update")
      .def_property_readonly("e2_rad_per_s", [](const StepController& c) { return c.controller.signals().e2_rad_per_s; },
                             "e₂ = ω_d − ω_m [rad/s] of the last update")
      .def("reset", [](StepController& c) { c.controller.reset(); }, "Back to the initial state.")
      .def("signals", [](const StepController& c) { return signals_dict(c.controller.signals()); },
           signals_doc.c_str())
      .def_property_readonly("type", [](const StepController& c) { return std::string(io::to_string(c.spec.type())); },
                             "pid or lqr")
      .def_property_readonly("name", [](const StepController& c) { return c.spec.name; });
  renamed_attribute(controller, "e1", "e1_rad");
  renamed_attribute(controller, "e2", "e2_rad_per_s");
  m.def(
      "_controller_from_scenario",
      [](const std::string& toml_text, const std::string& source) -> py::object {
        const io::Scenario sc = io::load_scenario_string(toml_text, source);
        const io::ControllerSpec& spec = sc.controllers.at(0);
        if (const auto* p = spec.smc()) return py::cast(SlidingModeController<double>(*p));  // the one SMC class
        return py::cast(StepController{spec, io::make_controller<double>(spec)});
      },
      "text"_a, "source"_a,
      "The first [[controller]] of a scenario text, step-level: a SlidingModeController for smc-*, else a Controller.");
}

}  // namespace dcservo::python
