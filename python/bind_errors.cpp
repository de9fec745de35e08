// python/bind_errors.cpp — dcservo::io::ConfigError becomes
// dcservo.errors.ConfigError (a ValueError) with the same message and its
// file/line/column/key parts.
#include <pybind11/pybind11.h>

#include "bind.hpp"
#include "dcservo/os/config_error.hpp"

namespace dcservo::python {

void bind_errors(pybind11::module_& /*m*/) {
  namespace py = pybind11;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::ConfigError& e) {
      py::object cls = py::module_::import("dcservo.errors").attr("ConfigError");
      py::object exc = cls(e.what(), e.file(), e.line(), e.column(), e.key(), e.problem());
      PyErr_SetObject(cls.ptr(), exc.ptr());
    }
  });
}

}  // namespace dcservo::python
