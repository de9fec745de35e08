// src/scenario/table_reader.hpp — reads one TOML table into a struct through its field
// list (scenario_sections.hpp): every key known, applying where it is
// written, of the right type and in its range, else a ConfigError with
// FILE:LINE:COL, the key and the allowed values. Private to the loader.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/did_you_mean.hpp"
#include "dcservo/scenario/scenario_sections.hpp"

namespace dcservo::io::detail {

inline std::string number_text(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

/// A Violation from check() as a problem text.
inline std::string violation_text(const Violation& v) {
  std::string s = v.rule.empty() ? std::string("value ") + number_text(v.value) + " out of range"
                                 : std::string(v.rule) + " (value " + number_text(v.value) + ")";
  if (v.element >= 0) s += " (element " + std::to_string(v.element + 1) + ")";
  return s;
}

/// A selector of the tables being read: an enum member and its current text.
/// The views are of static text: the field lists' keys, the enum tables and choices_of.
struct Selector {
  std::string_view key;      // "type", "method", ... ("" for a member that is no key)
  std::string label;         // "controller type", "estimator method", ...
  std::string_view choices;  // "a|b|c"
  std::string_view value;
};

/// Why `applies` words do not hold for the selectors ("" when they do): the
/// words of each selector (selector_words, scenario_schema.hpp) must name its value.
inline std::string not_applying(std::string_view applies, const std::vector<Selector>& selectors) {
  if (applies.empty()) return {};
  for (const Selector& s : selectors) {
    if (selector_allows(applies, s.key, s.choices, s.value)) continue;
    return "does not apply to " + s.label + " '" + std::string(s.value) + "' (applies to: " +
           bar_list(selector_words(applies, s.key, s.choices)) + ")";
  }
  return {};
}

inline std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
  }
}

class TableReader {
 public:
  TableReader(const std::string& file, const toml::table& table, std::string section,
              std::vector<Selector> selectors = {})
      : file_(file), table_(table), section_(std::move(section)), inherited_(std::move(selectors)) {
    selectors_ = inherited_;
  }

  [[noreturn]] void fail_at(const toml::source_region& where, std::string_view key, const std::string& problem) const {
    // A node from a base scenario (`extends`) carries the base file's name.
    const std::string& file = where.path && !where.path->empty() ? *where.path : file_;
    throw ConfigError(file, int(where.begin.line), int(where.begin.column), path(key), problem);
  }
  /// At the key's line if it is written, else at the table's.
  [[noreturn]] void fail(std::string_view key, const std::string& problem) const {
    if (const toml::node* n = table_.get(key)) fail_at(n->source(), key, problem);
    fail_at(table_.source(), key, problem);
  }
  [[nodiscard]] std::string path(std::string_view key) const {
    return section_.empty() ? std::string(key) : section_ + "." + std::string(key);
  }
  [[nodiscard]] bool has(std::string_view key) const { return table_.contains(key); }
  [[nodiscard]] const toml::table& table() const { return table_; }
  [[nodiscard]] const std::string& section() const { return section_; }
  [[nodiscard]] const std::vector<Selector>& selectors() const { return selectors_; }

  /// The sub-table `key` (nullptr if absent).
  [[nodiscard]] const toml::table* subtable(std::string_view key) const {
    const toml::node* n = table_.get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(key, "expected a table [" + path(key) + "]");
    return n->as_table();
  }
  /// The array of tables `key` (empty if absent).
  [[nodiscard]] std::vector<const toml::table*> table_array(std::string_view key) const {
    std::vector<const toml::table*> out;
    const toml::node* n = table_.get(key);
    if (n == nullptr) return out;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, "expected an array of tables [[" + path(key) + "]]");
    for (const auto& e : *a) {
      if (!e.is_table()) fail_at(e.source(), key, "expected an array of tables [[" + path(key) + "]]");
      out.push_back(e.as_table());
    }
    return out;
  }

  /// Reads obj from this table: the `fields` keys, the named sub-tables of
  /// nested structs, and `arrays` (tables of tables the caller reads). With
  /// `after_selectors(obj)` run once the enum keys are read (to derive others).
  template <typename Obj, typename Tuple, typename After>
  void read(Obj& obj, const Tuple& fields, const std::vector<std::string_view>& arrays,
            const std::vector<std::string_view>& required, After&& after_selectors,
            const std::string& applies = {}) {
    check_known(obj, fields, arrays, applies);
    for (auto key : required)
      if (!has(key)) fail_at(table_.source(), key, "missing (allowed: " + allowed_for(obj, fields, key) + ")");
    walk_fields(obj, fields, applies, [&](const KeyView& v, auto& m) {  // the selectors first
      if constexpr (std::is_enum_v<std::decay_t<decltype(m)>>)
        if (v.count == 0 && !v.key.empty() && has(v.key)) read_value(v, m);
    }, [](auto&&...) {});
    after_selectors(obj);
    selectors_ = with_own_selectors(obj, fields, applies);
    check_applies(obj, fields, applies);
    walk_fields(obj, fields, applies, [&](const KeyView& v, auto& m) {
      if (!v.key.empty() && v.count >= 0 && has(v.key) && not_applying(v.applies, selectors_).empty())
        read_value(v, m);
    }, [&](std::string_view name, auto& sub, const std::string& a) {
      const toml::table* t = subtable(name);
      if (t == nullptr) return;
      TableReader inner(file_, *t, path(name), selectors_);
      inner.read(sub, fields_of<std::decay_t<decltype(sub)>>(), {}, {}, [](auto&) {}, a);
    });
  }

  /// Reads one value into m: type, finiteness and range from the key's view.
  template <typename M>
  void read_value(const KeyView& v, M& m) const {
    const toml::node& n = *table_.get(v.key);
    // Only a message needs the allowed values: written on failure, not per key read.
    const auto allowed = [&] { return allowed_text(key_spec(section_, v, m)); };
    if constexpr (IsStdArray<M>::value) {
      const int count = v.count > 0 ? v.count : int(m.size());
      if (count == 1) {
        m[std::size_t(v.first)] = typename M::value_type(number(n, v, allowed));
      } else {
        const toml::array* a = n.as_array();
        if (a == nullptr || int(a->size()) != count)
          fail(v.key, "expected an array of two numbers (allowed: " + allowed() + ")");
        for (int e = 0; e < count; ++e)
          m[std::size_t(v.first + e)] = typename M::value_type(number(*a->get(std::size_t(e)), v, allowed));
      }
    } else if constexpr (std::is_same_v<M, bool>) {
      if (!n.is_boolean()) fail(v.key, "expected true or false, got " + type_name(n));
      m = n.as_boolean()->get();
    } else if constexpr (std::is_enum_v<M>) {
      const std::string text = string(n, v.key, allowed);
      const auto value = enum_from_text<M>(text);
      if (!value) fail(v.key, "'" + text + "' is not allowed (allowed: " + allowed() + ")");
      m = *value;
    } else if constexpr (std::is_integral_v<M>) {
      if (!n.is_integer()) fail(v.key, "expected an integer, got " + type_name(n) + " (allowed: " + allowed() + ")");
      const std::int64_t x = n.as_integer()->get();
      if (!v.range.contains(double(x)))
        fail(v.key, "value " + std::to_string(x) + " out of range (allowed: " + allowed() + ")");
      m = M(x);
    } else if constexpr (std::is_floating_point_v<M>) {
      m = M(number(n, v, allowed));
    } else if constexpr (std::is_same_v<M, std::string>) {
      m = string(n, v.key, allowed);
    }
  }

 private:
  [[nodiscard]] std::string last_part() const {
    const auto dot = section_.rfind('.');
    return dot == std::string::npos ? section_ : section_.substr(dot + 1);
  }

  template <typename Obj, typename Tuple>
  std::vector<Selector> with_own_selectors(Obj& obj, const Tuple& fields, const std::string& applies) const {
    std::vector<Selector> out = inherited_;
    walk_fields(obj, fields, applies, [&](const KeyView& v, auto& m) {
      using M = std::decay_t<decltype(m)>;
      if constexpr (HasEnumTable<M>) {
        const std::string what = v.key.empty()        ? std::string("switching gain")
                                 : last_part().empty() ? std::string(v.key)
                                                       : last_part() + " " + std::string(v.key);
        static const std::string choices = choices_of<M>();
        out.push_back({v.key, what, choices, enum_text(m)});
      }
    }, [](auto&&...) {});
    return out;
  }

  template <typename Obj, typename Tuple>
  void check_known(Obj& obj, const Tuple& fields, const std::vector<std::string_view>& arrays,
                   const std::string& applies) {
    std::vector<std::string_view> known;  // the field lists' names: static text
    walk_fields(obj, fields, applies, [&](const KeyView& v, auto&) {
      if (!v.key.empty() && std::find(known.begin(), known.end(), v.key) == known.end()) known.push_back(v.key);
    }, [&](std::string_view name, auto&, const std::string&) { known.push_back(name); });
    for (auto a : arrays) known.push_back(a);
    for (auto&& [k, node] : table_) {
      if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
      std::string list;
      for (const auto name : known) (list += list.empty() ? "" : ", ") += name;
      fail_at(k.source(), k.str(), "unknown key" + did_you_mean(k.str(), known) + " (known here: " + list + ")");
    }
  }

  /// Every written key must have a field that applies here (or be a sub-table that does).
  /// One walk over the fields; the first written key (in the table's order,
  /// sorted by name) with a field or sub-table of its name, none of which
  /// applies, fails with the first reason in field order.
  template <typename Obj, typename Tuple>
  void check_applies(Obj& obj, const Tuple& fields, const std::string& applies) {
    struct Written {
      std::string_view key;
      bool applies = false;
      std::string why;  // of the first field of this name that does not apply
    };
    std::vector<Written> written;
    const auto note = [&](std::string_view key, std::string_view field_applies) {
      if (key.empty() || !has(key)) return;
      auto w = std::find_if(written.begin(), written.end(), [&](const Written& x) { return x.key == key; });
      if (w == written.end()) w = written.insert(written.end(), Written{key, false, {}});
      if (w->applies) return;
      std::string why = not_applying(field_applies, selectors_);
      if (why.empty()) w->applies = true;
      else if (w->why.empty()) w->why = std::move(why);
    };
    walk_fields(obj, fields, applies, [&](const KeyView& v, auto&) { note(v.key, v.applies); },
                [&](std::string_view name, auto&, const std::string& a) { note(name, a); });
    for (auto&& entry : table_) {
      const auto& k = entry.first;  // a named reference: lambdas cannot capture a structured binding in clang 14
      const auto w = std::find_if(written.begin(), written.end(), [&](const Written& x) { return x.key == k.str(); });
      if (w != written.end() && !w->applies && !w->why.empty()) fail_at(k.source(), k.str(), w->why);
    }
  }

  template <typename Obj, typename Tuple>
  std::string allowed_for(Obj& obj, const Tuple& fields, std::string_view key) const {
    std::string out;
    walk_fields(obj, fields, {}, [&](const KeyView& v, auto& m) {
      if (v.key == key && out.empty()) out = allowed_text(key_spec(section_, v, m));
    }, [](auto&&...) {});
    return out;
  }

  template <typename Allowed>
  double number(const toml::node& n, const KeyView& v, const Allowed& allowed) const {
    double x = 0.0;
    if (n.is_integer()) x = double(n.as_integer()->get());
    else if (n.is_floating_point()) x = n.as_floating_point()->get();
    else fail_at(n.source(), v.key, "expected a number, got " + type_name(n) + " (allowed: " + allowed() + ")");
    if (!v.range.contains(x)) {
      if (!std::isfinite(x)) fail_at(n.source(), v.key, "value " + number_text(x) + " is not finite (allowed: " + allowed() + ")");
      fail_at(n.source(), v.key, "value " + number_text(x) + " out of range (allowed: " + allowed() + ")");
    }
    return x;
  }
  template <typename Allowed>
  std::string string(const toml::node& n, std::string_view key, const Allowed& allowed) const {
    if (!n.is_string()) fail(key, "expected a string, got " + type_name(n) + " (allowed: " + allowed() + ")");
    return n.as_string()->get();
  }

  const std::string& file_;
  const toml::table& table_;
  std::string section_;
  std::vector<Selector> inherited_;   // of the enclosing tables
  std::vector<Selector> selectors_;   // inherited_ and this table's enum members
};

}  // namespace dcservo::io::detail
