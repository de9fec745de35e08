// python/bind_options.hpp — a command's options struct from Python keywords,
// by its field list (dcservo/options/command_options.hpp): the keyword is the key,
// an unknown or renamed keyword is refused (naming the new name or the
// closest), each value is checked against its range before it is stored
// (NaN, ±inf, 1.5 for an integer, −1 for a count), enum texts convert through
// their table; then io::require_options. Every refusal is the ConfigError the
// CLI gives (dcservo.ConfigError, a ValueError), with the key spelt as Python spells it.
#pragma once

#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <pybind11/pybind11.h>

#include "dcservo/options/command_options.hpp"

namespace dcservo::python {

template <Described S>
[[nodiscard]] S options_from_python(const pybind11::dict& d, std::string_view command,
                                    std::span<const io::RenamedOption> renamed = {}) {
  namespace py = pybind11;
  constexpr auto py_spelling = io::Spelling::python;
  S s{};
  const std::vector<std::string_view> keys = io::option_keys<S>();
  for (const auto& item : d) {
    const std::string name = py::str(item.first);
    bool known = false;
    for (auto k : keys) known = known || k == name;
    if (!known) io::fail_unknown_option(command, name, py_spelling, keys, renamed);
  }
  io::for_each_option(s, [&](const auto& f, auto& member) {
    using M = std::decay_t<decltype(member)>;
    const std::string key(f.key);
    if (!d.contains(key) || d[key.c_str()].is_none()) return;
    const py::object v = d[key.c_str()];
    if constexpr (HasEnumTable<M>) {
      member = io::enum_option<M>(command, f.key, py_spelling, py::str(v).cast<std::string>());
    } else if constexpr (std::is_same_v<M, bool>) {
      member = v.cast<bool>();
    } else {
      const double x = v.cast<double>();
      if (!f.range.contains(x) || (io::kIntegerOption<M> && x != std::floor(x)))
        io::fail_option(command, f.key, py_spelling, x, f.unit, f.range, io::kIntegerOption<M>);
      if constexpr (io::kIntegerOption<M>)
        member = py::isinstance<py::int_>(v) ? v.cast<M>() : static_cast<M>(x);
      else
        member = static_cast<M>(x);
    }
  });
  io::require_options(s, command, py_spelling);
  return s;
}

}  // namespace dcservo::python
