// dcservo._dcservo — the bindings, one concern per file (python/bind_*.cpp).
// Each file defines one `bind_<concern>(module)`; bindings.cpp's
// PYBIND11_MODULE calls them in order.
#pragma once

#include <pybind11/pybind11.h>

namespace dcservo::python {

void bind_identify(pybind11::module_& m);

}  // namespace dcservo::python
