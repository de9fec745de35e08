// dcservo._dcservo — the bindings, one concern per file (python/bind_*.cpp).
// Each file defines one `bind_<concern>(module)`; bindings.cpp's
// PYBIND11_MODULE calls them in order.
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace dcservo::python {
/// A JSON value as the Python object json.loads would give, except that a
/// non-finite number is None (as null in summary.json). python/bind_run.cpp.
pybind11::object to_python(const nlohmann::json& j);
/// dcservo::io::ConfigError as dcservo.errors.ConfigError.
void bind_errors(pybind11::module_& m);
/// The scenario runner (_run_file, _run_string, _check_*) and SIGNAL_NAMES.
void bind_run(pybind11::module_& m);
/// Step-level plant, sensors, references and the voltage limit.
void bind_plant(pybind11::module_& m);
/// Step-level estimator and controllers.
void bind_controllers(pybind11::module_& m);
void bind_cli(pybind11::module_& m);  // bind_cli.cpp: `python3 -m dcservo`
void bind_notebook(pybind11::module_& m);  // python/bind_notebook.cpp: table formatter, dcservo.controller
void bind_sweep(pybind11::module_& m);
void bind_identify(pybind11::module_& m);

}  // namespace dcservo::python
