// python/bind_common.hpp — what the binding files share: number text, the
// ValueError of a bad argument, check() (parameter_fields.hpp) as that error,
// the one dict of a controller's signals (named by sample_record.hpp's list),
// and the errors of a renamed attribute or keyword (docs/names.md).
#pragma once

#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>

#include <pybind11/pybind11.h>

#include "dcservo/control_input.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/sample_record.hpp"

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

/// A controller's internal signals as the one Python dict both step APIs return,
/// keyed by their CSV column names (sample_record.hpp; NaN: not a signal of that controller).
inline py::dict signals_dict(const ControllerSignals<double>& s) {
  py::dict d;
  for (const auto& c : kControllerSignalColumns<double>) d[py::str(std::string(signal_name(c.to)))] = s.*c.from;
  return d;
}

/// "{e1_rad [rad], e2_rad_per_s [rad/s], …}": the keys of signals_dict with their units, for docstrings.
inline std::string signals_dict_keys() {
  std::string text = "{";
  for (const auto& c : kControllerSignalColumns<double>) {
    const std::size_t n = signal_index(c.to);
    text += (text.size() > 1 ? ", " : "") + std::string(kSignalNames[n]) + " [" + std::string(kSignalUnits[n]) + "]";
  }
  return text + "}";
}

/// "Where.old is renamed: .new": the one text of a renamed Python name (docs/names.md).
inline std::string renamed_text(const std::string& where, const std::string& old_name, const std::string& new_name) {
  return where + "." + old_name + " is renamed: ." + new_name;
}

/// Keeps the old name of an attribute of `cls` as a read-only property whose
/// reading raises AttributeError naming the new one (hasattr is then false).
template <typename Class>
void renamed_attribute(Class& cls, const char* old_name, const char* new_name, const std::string& note = "") {
  std::string what = renamed_text(py::str(cls.attr("__name__")), old_name, new_name);
  if (!note.empty()) what += " " + note;
  cls.def_property_readonly(
      old_name, [what](const py::object&) -> py::object { throw py::attribute_error(what); },
      "Renamed: reading it raises AttributeError naming the new name (docs/names.md).");
}

/// For a function that takes **keys after its named arguments: TypeError for any
/// key in `keys`, naming the new spelling where the key is a renamed one.
inline void refuse_keywords(const std::string& where, const py::kwargs& keys,
                            std::initializer_list<std::pair<const char*, const char*>> renamed) {
  for (const auto& item : keys) {
    const std::string key = py::str(item.first);
    for (const auto& [old_name, new_name] : renamed)
      if (key == old_name)
        throw py::type_error(where + "(" + key + "=...) is renamed: " + where + "(" + new_name + "=...)");
    throw py::type_error(where + "() got an unexpected keyword argument '" + key + "'");
  }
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
