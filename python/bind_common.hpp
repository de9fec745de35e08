// python/bind_common.hpp — what the binding files share: number text, the
// ValueError of a bad argument, check() (parameter_fields.hpp) as that error,
// and the one dict of a controller's signals.
#pragma once

#include <sstream>
#include <string>

#include <pybind11/pybind11.h>

#include "dcservo/control_input.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::python {

namespace py = pybind11;

[[noreturn]] inline void bad(const std::string& what) { throw py::value_error(what); }

inline std::string num(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

/// Throws ValueError "key[element] = value (allowed: range)" (or the rule) for a violated check().
inline void require(const Violation& v) {
  if (v.ok()) return;
  io::KeySpec s{"", v.key, io::ValueKind::number};
  s.min = v.range.lo;
  s.max = v.range.hi;
  s.min_open = v.range.lo_open;
  s.max_open = v.range.hi_open;
  std::string key(v.key);
  if (v.element >= 0) key += "[" + std::to_string(v.element) + "]";
  std::string what = key + " = " + num(v.value) + " (allowed: " + io::allowed_text(s) + ")";
  if (!v.rule.empty()) what += ": " + std::string(v.rule);
  bad(what);
}

/// A controller's internal signals as the one Python dict both step APIs return
/// (NaN: not a signal of that controller).
inline py::dict signals_dict(const ControllerSignals<double>& s) {
  using namespace pybind11::literals;
  return py::dict("e1_rad"_a = s.angle_error_rad, "e2_rad_per_s"_a = s.velocity_error_rad_per_s,
                  "sigma"_a = s.sliding_variable, "rho"_a = s.switching_gain, "a_hat_per_s"_a = s.estimate_a_per_s,
                  "b_hat"_a = s.estimate_b, "d_hat_rad_per_s2"_a = s.load_estimate_rad_per_s2);
}

/// The value of E named `text`, else ValueError "what 'text' (allowed: a, b)".
template <typename E>
E enum_argument(const std::string& what, const std::string& text) {
  if (const auto e = enum_from_text<E>(text)) return *e;
  std::string allowed;
  for (const auto& e : enum_table(EnumTag<E>{})) allowed += (allowed.empty() ? "" : ", ") + std::string(e.text);
  bad(what + " '" + text + "' (allowed: " + allowed + ")");
}

}  // namespace dcservo::python
