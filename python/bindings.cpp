// dcservo._dcservo — pybind11 bindings of the numeric core (double) and the
// scenario runner, one concern per file (bind.hpp). The Python package
// (python/dcservo/__init__.py) wraps the runner in dcservo.run; the
// step-level classes are used as they are.
#include <pybind11/pybind11.h>

#include "bind.hpp"

PYBIND11_MODULE(_dcservo, m) {
  m.doc() = "dcservo compiled core (double precision): plant, sensors, RLS, controllers, scenario runner";
  m.attr("version") = DCSERVO_VERSION;
  dcservo::python::bind_cli(m);
  dcservo::python::bind_sweep(m);
  dcservo::python::bind_identify(m);
  dcservo::python::bind_notebook(m);
  dcservo::python::bind_errors(m);
  dcservo::python::bind_run(m);
  dcservo::python::bind_plant(m);
  dcservo::python::bind_controllers(m);
}
