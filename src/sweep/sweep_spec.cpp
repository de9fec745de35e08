// Sweep files (docs/model.md §13): parsing, key resolution against the
// scenario schema, per-run draws and the per-run scenario (the parsed base
// table edited in place and loaded through the normal loader).
#include <algorithm>
#include <cmath>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>

#include <toml++/toml.h>

#include "dcservo/gaussian_noise.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/scenario/scenario_sections.hpp"
#include "dcservo/sweep/sweep.hpp"
#include "scenario/scenario_toml.hpp"

namespace dcservo::io {

/// One step of a key's path: a key in a table, or a position in an array of tables.
struct KeyStep {
  std::string key;
  std::size_t index = 0;
  bool is_index = false;
};

struct KeyPath {
  std::vector<KeyStep> steps;  // the last step is the key itself
  int element = -1;            // pair element (0 or 1), or -1
  const KeySpec* spec = nullptr;
};

struct SweepTables {
  toml::table base;
  std::vector<KeyPath> paths;  // one per sweep.vary entry
  std::vector<std::size_t> grid_strides;  // per vary entry (grid only; 0 otherwise)
  // Some [[vary]] key is a controller's, or the sample time (which the robust filters are checked
  // against, at their keys): each run reads its [[controller]] tables. Otherwise runs reuse the base's.
  bool controllers_vary = false;
};

namespace {

std::string text_of(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// The file through the bounded reader (input_file.hpp); a refusal of the base scenario names the sweep file's line.
std::string read_file(const std::string& path, const std::string& who, int line, const std::string& key,
                      const InputKind& kind) {
  if (who == path) return read_input_file(path, kind);
  try {
    return read_input_file(path, kind);
  } catch (const ConfigError& e) {
    throw ConfigError(who, line, 0, key, e.what());
  }
}

std::uint64_t fnv1a(std::uint64_t h, std::string_view s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

int line_of(const toml::node& n) { return int(n.source().begin.line); }
int column_of(const toml::node& n) { return int(n.source().begin.column); }

/// Reads the sweep file's own keys with their lines.
class SweepReader {
 public:
  SweepReader(const std::string& file, const toml::table& t, std::string section)
      : file_(file), t_(t), section_(std::move(section)) {}

  [[noreturn]] void fail(std::string_view key, const std::string& problem) const {
    const toml::node* n = t_.get(key);
    const toml::node& where = n ? *n : static_cast<const toml::node&>(t_);
    throw ConfigError(file_, line_of(where), column_of(where), path(key), problem);
  }
  std::string path(std::string_view key) const {
    return section_.empty() ? std::string(key) : section_ + "." + std::string(key);
  }
  bool has(std::string_view key) const { return t_.contains(key); }
  void check_keys(std::initializer_list<std::string_view> known) const {
    for (auto&& [k, v] : t_) {
      if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
      std::string list;
      for (auto s : known) list += (list.empty() ? "" : ", ") + std::string(s);
      throw ConfigError(file_, int(k.source().begin.line), int(k.source().begin.column), path(k.str()),
                        "unknown key (known here: " + list + ")");
    }
  }
  std::string string(std::string_view key) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) fail(key, "missing");
    if (!n->is_string()) fail(key, "expected a string");
    return n->as_string()->get();
  }
  std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi, std::int64_t def, bool required) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) {
      if (required) fail(key, "missing (allowed: integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
      return def;
    }
    if (!n->is_integer()) fail(key, "expected an integer (allowed: integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
    const std::int64_t x = n->as_integer()->get();
    if (x < lo || x > hi)
      fail(key, "value " + std::to_string(x) + " out of range (allowed: integer in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "])");
    return x;
  }
  double number(std::string_view key) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) fail(key, "missing");
    return number_of(*n, key);
  }
  std::vector<double> numbers(std::string_view key) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) fail(key, "missing");
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, "expected an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) out.push_back(number_of(e, key));
    return out;
  }

 private:
  double number_of(const toml::node& n, std::string_view key) const {
    double x = 0;
    if (n.is_integer()) x = double(n.as_integer()->get());
    else if (n.is_floating_point()) x = n.as_floating_point()->get();
    else throw ConfigError(file_, line_of(n), column_of(n), path(key), "expected a number");
    if (!std::isfinite(x)) throw ConfigError(file_, line_of(n), column_of(n), path(key), "value is not finite");
    return x;
  }
  const std::string& file_;
  const toml::table& t_;
  std::string section_;
};

bool is_all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::vector<std::string> split_dots(std::string_view s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = s.find('.', start);
    out.emplace_back(s.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) return out;
    start = dot + 1;
  }
}

const toml::array* array_at(const toml::table& t, std::string_view key) {
  const toml::node* n = t.get(key);
  return n ? n->as_array() : nullptr;
}

/// Resolves a full key name against the schema and the base scenario. Throws
/// std::invalid_argument with the problem (the caller adds file and line).
KeyPath resolve(std::string_view full, const toml::table& base, const Scenario& scenario) {
  KeyPath p;
  std::string name(full);
  if (name.size() > 3 && name.back() == ']') {
    const std::size_t open = name.rfind('[');
    const std::string idx = open == std::string::npos ? "" : name.substr(open + 1, name.size() - open - 2);
    if (idx != "0" && idx != "1") throw std::invalid_argument("a pair element is written key[0] or key[1]");
    p.element = idx == "0" ? 0 : 1;
    name.resize(open);
  }
  auto unknown = [&](const std::string& why) -> std::invalid_argument {
    return std::invalid_argument("unknown key" + (why.empty() ? "" : " (" + why + ")") +
                                 "; keys are named as in docs/scenario-keys.md, e.g. plant.resistance_ohm, "
                                 "controller.<name or index>.kp, plant.schedule.<index>.at_s, controller.lqr.q[0]");
  };
  std::string section;
  std::string key;
  if (name.rfind("controller.", 0) == 0) {
    // controller.<name or index>.<key> | controller.<name or index>.estimator.<key>; names may contain dots.
    const std::string rest = name.substr(11);
    std::size_t index = scenario.controllers.size();
    std::string tail;
    for (std::size_t n = 0; n < scenario.controllers.size(); ++n) {
      const std::string& cn = scenario.controllers[n].name;
      if (rest.size() > cn.size() && rest.compare(0, cn.size(), cn) == 0 && rest[cn.size()] == '.') {
        index = n;
        tail = rest.substr(cn.size() + 1);
        break;
      }
    }
    if (index == scenario.controllers.size()) {
      const std::size_t dot = rest.find('.');
      const std::string head = rest.substr(0, dot);
      if (dot != std::string::npos && is_all_digits(head)) {
        index = std::size_t(std::stoull(head));
        tail = rest.substr(dot + 1);
      }
      if (index >= scenario.controllers.size()) {
        std::string names;
        for (std::size_t n = 0; n < scenario.controllers.size(); ++n)
          names += (n ? ", " : "") + scenario.controllers[n].name + " (" + std::to_string(n) + ")";
        throw unknown("no controller '" + head + "' in the base scenario; controllers: " + names);
      }
    }
    p.steps.push_back({"controller"});
    p.steps.push_back({"", index, true});
    if (tail.rfind("estimator.", 0) == 0) {
      p.steps.push_back({"estimator"});
      section = "controller.estimator";
      key = tail.substr(10);
    } else {
      section = "controller";
      key = tail;
    }
    const std::string type(to_string(scenario.controllers[index].type()));
    if (const KeySpec* s = find_key(section, key); s && !s->applies_to.empty()) {
      bool applies = false;
      std::string_view list = s->applies_to;
      std::size_t start = 0;
      while (start <= list.size()) {
        const std::size_t end = std::min(list.find('|', start), list.size());
        if (list.substr(start, end - start) == type) applies = true;
        start = end + 1;
      }
      if (!applies)
        throw std::invalid_argument("does not apply to controller '" + scenario.controllers[index].name +
                                    "' of type '" + type + "' (applies to: " + bar_list(s->applies_to) + ")");
    }
    if (key == "type" || key == "name") throw std::invalid_argument("not a numeric key");
  } else {
    const std::vector<std::string> parts = split_dots(name);
    if (parts.size() == 1) {
      key = parts[0];
    } else if (parts.size() == 2) {
      section = parts[0];
      key = parts[1];
      p.steps.push_back({section});
    } else if (parts.size() == 4 && is_all_digits(parts[2]) &&
               ((parts[0] == "plant" && parts[1] == "schedule") || (parts[0] == "sensor" && parts[1] == "fault") ||
                (parts[0] == "reference" && (parts[1] == "add" || parts[1] == "waypoint")))) {
      section = parts[0] + "." + parts[1];
      key = parts[3];
      const std::size_t index = std::size_t(std::stoull(parts[2]));
      const toml::table* parent = base.get_as<toml::table>(parts[0]);
      const toml::array* arr = parent ? array_at(*parent, parts[1]) : nullptr;
      const std::size_t have = arr ? arr->size() : 0;
      if (index >= have)
        throw std::invalid_argument("the base scenario has " + std::to_string(have) + " [[" + section +
                                    "]] table(s); index " + parts[2] + " is not one of them (0-based)");
      p.steps.push_back({parts[0]});
      p.steps.push_back({parts[1]});
      p.steps.push_back({"", index, true});
    } else {
      throw unknown("");
    }
  }
  if (section.rfind("design_plant", 0) == 0)
    throw std::invalid_argument("the design model is the base scenario's for every run (docs/sweeps.md); "
                                "vary the plant's keys instead");
  p.spec = find_key(section, key);
  if (p.spec == nullptr) throw unknown("");
  if (p.spec->kind != ValueKind::number && p.spec->kind != ValueKind::integer && p.spec->kind != ValueKind::number_pair)
    throw std::invalid_argument("not a numeric key (it is a " +
                                std::string(p.spec->kind == ValueKind::string ? "string" : "boolean") + ")");
  if (p.spec->kind == ValueKind::number_pair && p.element < 0)
    throw std::invalid_argument("a pair: vary one element, " + name + "[0] or " + name + "[1]");
  if (p.spec->kind != ValueKind::number_pair && p.element >= 0) throw std::invalid_argument("not a pair");
  p.steps.push_back({key});
  return p;
}

/// The table that holds the path's last key (created on the way if absent), or nullptr.
toml::table* parent_table(toml::table& root, const KeyPath& p, bool create) {
  toml::table* t = &root;
  toml::array* a = nullptr;
  for (std::size_t n = 0; n + 1 < p.steps.size(); ++n) {
    const KeyStep& s = p.steps[n];
    if (s.is_index) {
      if (a == nullptr || s.index >= a->size()) return nullptr;
      t = a->get(s.index)->as_table();
      a = nullptr;
      if (t == nullptr) return nullptr;
      continue;
    }
    const bool next_is_index = p.steps[n + 1].is_index;
    toml::node* child = t->get(s.key);
    if (child == nullptr) {
      if (!create || next_is_index) return nullptr;
      t->insert(s.key, toml::table{});
      child = t->get(s.key);
    }
    if (next_is_index) {
      a = child->as_array();
      if (a == nullptr) return nullptr;
    } else {
      t = child->as_table();
      if (t == nullptr) return nullptr;
    }
  }
  return t;
}

double base_value_of(const toml::table& root, const KeyPath& p);

/// The loaded base scenario's value of a [plant] key the file does not write (a
/// preset's or a datasheet's, which the schema's default is not), or nothing.
std::optional<double> plant_value_of(const Scenario& sc, const KeyPath& p) {
  if (p.steps.size() != 2 || p.steps[0].key != "plant") return std::nullopt;
  std::optional<double> out;
  Scenario copy = sc;
  walk_fields(copy, section_fields(PlantSection{}), {}, [&](const KeyView& v, auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_floating_point_v<M>)
      if (v.key == p.steps[1].key && v.count >= 0) out = double(m);
  }, [](auto&&...) {});
  return out;
}

double base_value_of(const toml::table& root, const KeyPath& p, const Scenario& sc) {
  const toml::table* t = parent_table(const_cast<toml::table&>(root), p, false);
  const toml::node* n = t ? t->get(p.steps.back().key) : nullptr;
  if (n == nullptr && p.element < 0)
    if (const std::optional<double> v = plant_value_of(sc, p)) return *v;
  return base_value_of(root, p);
}

double base_value_of(const toml::table& root, const KeyPath& p) {
  const toml::table* t = parent_table(const_cast<toml::table&>(root), p, false);
  const toml::node* n = t ? t->get(p.steps.back().key) : nullptr;
  if (p.element >= 0) {
    const toml::array* a = n ? n->as_array() : nullptr;
    const toml::node* e = a && a->size() == 2 ? a->get(std::size_t(p.element)) : nullptr;
    if (e && e->is_number()) return e->is_integer() ? double(e->as_integer()->get()) : e->as_floating_point()->get();
    return p.element == 0 ? p.spec->default_number : p.spec->default_second;
  }
  if (n && n->is_integer()) return double(n->as_integer()->get());
  if (n && n->is_floating_point()) return n->as_floating_point()->get();
  return p.spec->default_number;
}

void apply(toml::table& root, const KeyPath& p, double value) {
  toml::table* t = parent_table(root, p, true);
  if (t == nullptr) return;  // resolve() checked the path; unreachable
  const std::string& key = p.steps.back().key;
  toml::node* n = t->get(key);
  if (p.element >= 0) {
    toml::array* a = n ? n->as_array() : nullptr;
    if (a == nullptr || a->size() != 2) {
      t->insert_or_assign(key, toml::array{p.spec->default_number, p.spec->default_second});
      a = t->get(key)->as_array();
    }
    toml::node* e = a->get(std::size_t(p.element));
    if (toml::value<double>* f = e->as_floating_point()) f->get() = value;
    else a->replace(a->begin() + p.element, value);
    return;
  }
  if (p.spec->kind == ValueKind::integer) {
    const auto x = std::int64_t(value);
    if (toml::value<std::int64_t>* i = n ? n->as_integer() : nullptr) i->get() = x;
    else t->insert_or_assign(key, x);
    return;
  }
  if (toml::value<double>* f = n ? n->as_floating_point() : nullptr) f->get() = value;
  else t->insert_or_assign(key, value);
}

bool in_schema_range(const KeySpec& s, double x) {
  const bool below = s.min_open ? !(x > s.min) : !(x >= s.min);
  const bool above = s.max_open ? !(x < s.max) : !(x <= s.max);
  return !below && !above;
}

SweepKey read_vary(const SweepReader& r, const toml::table& t, const std::string& file, const KeyPath& path,
                   double base) {
  SweepKey k;
  k.key = r.string("key");
  k.line = line_of(t);
  k.base_value = base;
  k.integer = path.spec->kind == ValueKind::integer;
  const std::string d = r.has("distribution") ? r.string("distribution") : "";
  auto only = [&](std::initializer_list<std::string_view> keys) { r.check_keys(keys); };
  auto relative_of = [&](double rel) { return base * (1.0 + rel); };
  if (d == "uniform") {
    k.distribution = SweepDistribution::uniform;
    only({"key", "distribution", "low", "high", "relative"});
    if (r.has("relative")) {
      if (r.has("low") || r.has("high")) r.fail("relative", "give either low and high or relative = [lo, hi], not both");
      const auto rel = r.numbers("relative");
      if (rel.size() != 2) r.fail("relative", "expected [lo, hi] (relative changes, e.g. [-0.1, 0.1])");
      if (rel[0] > rel[1]) r.fail("relative", "lo > hi (allowed: lo ≤ hi)");
      k.relative = true;
      k.low = std::min(relative_of(rel[0]), relative_of(rel[1]));
      k.high = std::max(relative_of(rel[0]), relative_of(rel[1]));
    } else {
      if (!r.has("low") && !r.has("high"))
        r.fail("low", "missing: a uniform [[vary]] needs low and high, or relative = [lo, hi]");
      k.low = r.number("low");
      k.high = r.number("high");
      if (k.low > k.high) r.fail("low", "low = " + text_of(k.low) + " > high = " + text_of(k.high) + " (allowed: low ≤ high)");
    }
    for (double x : {k.low, k.high})
      if (!in_schema_range(*path.spec, x))
        r.fail(r.has("relative") ? "relative" : "low",
               "the range reaches " + text_of(x) + ", outside " + k.key + "'s allowed " + allowed_text(*path.spec));
  } else if (d == "normal") {
    k.distribution = SweepDistribution::normal;
    only({"key", "distribution", "mean", "std", "relative_std"});
    k.mean = r.has("mean") ? r.number("mean") : base;
    if (r.has("std") == r.has("relative_std")) r.fail("std", "give exactly one of std and relative_std");
    if (r.has("relative_std")) {
      const double rs = r.number("relative_std");
      if (rs < 0) r.fail("relative_std", "value " + text_of(rs) + " < 0 (allowed: ≥ 0)");
      k.relative = true;
      k.std_dev = rs * std::abs(k.mean);
    } else {
      k.std_dev = r.number("std");
      if (k.std_dev < 0) r.fail("std", "value " + text_of(k.std_dev) + " < 0 (allowed: ≥ 0)");
    }
  } else if (d == "lognormal") {
    k.distribution = SweepDistribution::lognormal;
    only({"key", "distribution", "median", "sigma"});
    k.relative = !r.has("median");
    k.median = r.has("median") ? r.number("median") : base;
    if (!(k.median > 0)) r.fail(r.has("median") ? "median" : "key", "lognormal needs a median > 0, got " + text_of(k.median));
    k.sigma = r.number("sigma");
    if (k.sigma < 0) r.fail("sigma", "value " + text_of(k.sigma) + " < 0 (allowed: ≥ 0)");
  } else if (d == "grid") {
    k.distribution = SweepDistribution::grid;
    only({"key", "distribution", "values", "relative"});
    if (r.has("values") == r.has("relative")) r.fail("values", "give exactly one of values and relative");
    k.relative = r.has("relative");
    k.values = r.numbers(k.relative ? "relative" : "values");
    if (k.values.empty()) r.fail(k.relative ? "relative" : "values", "an empty grid (allowed: one or more values)");
    for (double& x : k.values) {
      if (k.relative) x = relative_of(x);
      if (k.integer) x = std::round(x);
      if (!in_schema_range(*path.spec, x))
        r.fail(k.relative ? "relative" : "values",
               "value " + text_of(x) + " outside " + k.key + "'s allowed " + allowed_text(*path.spec));
    }
  } else {
    r.fail("distribution", (d.empty() ? std::string("missing") : "'" + d + "' is not allowed") +
                               " (allowed: one of: uniform, normal, lognormal, grid)");
  }
  (void)file;
  return k;
}

Sweep parse_sweep(std::string_view sweep_text, const std::string& sweep_source, const std::string* scenario_text_in,
                  const std::string& scenario_source_in) {
  toml::table root;
  try {
    root = toml::parse(sweep_text, sweep_source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(sweep_source, int(e.source().begin.line), int(e.source().begin.column), "",
                      "TOML syntax error: " + std::string(e.description()));
  }
  SweepReader top(sweep_source, root, "");
  top.check_keys({"scenario", "runs", "seed", "vary"});
  Sweep sw;
  sw.source = sweep_source;
  const std::string scenario_key = top.string("scenario");
  const int scenario_line = line_of(*root.get("scenario"));
  std::string base_text;
  if (scenario_text_in != nullptr) {
    base_text = *scenario_text_in;
    sw.scenario_source = scenario_source_in.empty() ? scenario_key : scenario_source_in;
  } else {
    namespace fs = std::filesystem;
    const fs::path p = fs::path(scenario_key).is_absolute() ? fs::path(scenario_key)
                                                             : fs::path(sweep_source).parent_path() / scenario_key;
    sw.scenario_source = p.lexically_normal().string();
    base_text = read_file(sw.scenario_source, sweep_source, scenario_line, "scenario", kScenarioInput);
  }
  const std::int64_t runs = [&] {
    const toml::node* n = root.get("runs");
    if (n && n->is_integer() && (n->as_integer()->get() <= 0 || n->as_integer()->get() > std::int64_t(kMaxSweepRuns)))
      top.fail("runs", "value " + std::to_string(n->as_integer()->get()) +
                           " out of range (allowed: integer in [1, 1000000000])");
    return top.integer("runs", 1, std::int64_t(kMaxSweepRuns), 0, true);
  }();
  sw.runs = std::uint64_t(runs);
  sw.seed = std::uint64_t(top.integer("seed", 0, std::numeric_limits<std::int64_t>::max(), 1, false));
  const auto base_error = [&](const ConfigError& e) {
    return ConfigError(sweep_source, scenario_line, 0, "scenario", "the base scenario does not load: " + std::string(e.what()));
  };
  ScenarioDocument doc;
  try {
    doc = parse_scenario_toml(base_text, sw.scenario_source, std::filesystem::path(sw.scenario_source));
  } catch (const ConfigError& e) {
    throw base_error(e);
  }
  // A base that extends another is hashed resolved: a change to either file is a different sweep.
  const std::string resolved_text = scenario_text(doc, base_text);
  sw.hash = [&] {
    std::uint64_t h = fnv1a(0xcbf29ce484222325ULL, "dcservo-sweep");
    h = fnv1a(h, std::string_view("\0", 1));
    h = fnv1a(h, sweep_text);
    h = fnv1a(h, std::string_view("\0", 1));
    h = fnv1a(h, resolved_text);
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return "fnv1a64:" + std::string(buf);
  }();

  auto tables = std::make_shared<SweepTables>();
  tables->base = std::move(doc.root);
  try {
    sw.base = load_scenario_table(tables->base, sw.scenario_source);
  } catch (const ConfigError& e) {
    throw base_error(e);
  }

  const toml::node* vary_node = root.get("vary");
  const toml::array* vary = vary_node ? vary_node->as_array() : nullptr;
  if (vary_node && !vary) top.fail("vary", "expected an array of tables [[vary]]");
  std::size_t grid_stride = 1;
  if (vary) {
    for (std::size_t n = 0; n < vary->size(); ++n) {
      const toml::table* t = vary->get(n)->as_table();
      if (t == nullptr) top.fail("vary", "expected an array of tables [[vary]]");
      SweepReader r(sweep_source, *t, "vary");
      const std::string key = r.string("key");
      for (const auto& k : sw.vary)
        if (k.key == key) r.fail("key", "'" + key + "' is varied twice (line " + std::to_string(k.line) + ")");
      KeyPath path;
      try {
        path = resolve(key, tables->base, sw.base);
      } catch (const std::invalid_argument& e) {
        r.fail("key", "'" + key + "': " + e.what());
      }
      sw.vary.push_back(read_vary(r, *t, sweep_source, path, base_value_of(tables->base, path, sw.base)));
      tables->paths.push_back(path);
      tables->controllers_vary = tables->controllers_vary || path.steps.front().key == "controller" ||
                                 path.steps.front().key == "sample_time_s";
      std::size_t stride = 0;
      if (sw.vary.back().distribution == SweepDistribution::grid) {
        stride = grid_stride;
        grid_stride *= sw.vary.back().values.size();
      }
      tables->grid_strides.push_back(stride);
    }
  }
  sw.tables = tables;
  // Run 0 through the loader: catches what only the loader knows (cross-key checks) before any output.
  (void)sweep_scenario(sw, 0);
  return sw;
}

}  // namespace

Sweep load_sweep_file(const std::string& path) {
  const std::string text = read_file(path, path, 0, "", kSweepInput);
  return parse_sweep(text, path, nullptr, "");
}

Sweep load_sweep_string(std::string_view sweep_text, const std::string& sweep_source, std::string_view scenario_text,
                        const std::string& scenario_source) {
  const std::string text(scenario_text);
  return parse_sweep(sweep_text, sweep_source, &text, scenario_source);
}

std::vector<double> sweep_draw(const Sweep& sw, std::uint64_t run) {
  std::vector<double> out(sw.vary.size());
  for (std::size_t k = 0; k < sw.vary.size(); ++k) {
    const SweepKey& v = sw.vary[k];
    GaussianNoise g(mix(mix(mix(sw.seed) ^ run) ^ std::uint64_t(k)));
    double x = 0;
    switch (v.distribution) {
      case SweepDistribution::uniform: x = v.low + (v.high - v.low) * (g.uniform() - 0x1.0p-53); break;
      case SweepDistribution::normal: x = v.mean + v.std_dev * g.normal(); break;
      case SweepDistribution::lognormal: x = v.median * std::exp(v.sigma * g.normal()); break;
      case SweepDistribution::grid: {
        const std::size_t stride = sw.tables->grid_strides[k];
        x = v.values[(run / stride) % v.values.size()];
        break;
      }
    }
    if (v.integer) x = std::round(x);
    out[k] = x;
  }
  return out;
}

namespace {

/// The base table with run `run`'s values applied. `with_controllers = false`
/// leaves the [[controller]] array out (the run reuses the base's loaded controllers).
toml::table run_table(const Sweep& sw, std::uint64_t run, std::vector<double>& values, bool with_controllers = true) {
  values = sweep_draw(sw, run);
  toml::table t;
  if (with_controllers) t = sw.tables->base;
  else
    for (auto&& [key, node] : sw.tables->base)
      if (key != "controller") t.insert(key, node);
  for (std::size_t k = 0; k < values.size(); ++k) apply(t, sw.tables->paths[k], values[k]);
  return t;
}

std::string run_label(const Sweep& sw, std::uint64_t run, const std::vector<double>& values) {
  std::string s = "run " + std::to_string(run);
  for (std::size_t k = 0; k < values.size(); ++k) s += (k ? ", " : " (") + sw.vary[k].key + " = " + text_of(values[k]);
  return s + (values.empty() ? "" : ")");
}

}  // namespace

Scenario sweep_scenario(const Sweep& sw, std::uint64_t run) {
  std::vector<double> values;
  const bool reuse = !sw.tables->controllers_vary;
  const toml::table t = run_table(sw, run, values, !reuse);
  try {
    // The design model is the base scenario's nominal plant, without the run's variation (docs/model.md §8),
    // given to the load so that each LQR's K is solved on that plant: once per run when a controller key
    // varies, else once for the sweep (the base's controllers, loaded on the same nominal, are reused).
    return load_scenario_table(t, sw.scenario_source, &sw.base.nominal, reuse ? &sw.base.controllers : nullptr);
  } catch (const ConfigError& e) {
    throw ConfigError(sw.source, 0, 0, "", run_label(sw, run, values) + " does not load: " + e.what());
  }
}

std::string sweep_scenario_toml(const Sweep& sw, std::uint64_t run) {
  std::vector<double> values;
  toml::table t = run_table(sw, run, values);
  if (!t.contains("design_plant")) {
    // Every run designs on the base's nominal plant (sweep_scenario): written as [design_plant],
    // the base's [plant] without what the nominal leaves out, so that `dcservo run` of this file
    // designs the LQR and prices Eq. 40 as the sweep's row did.
    toml::table design;
    if (const toml::table* plant = sw.tables->base["plant"].as_table()) design = *plant;
    for (auto key : {"schedule", "attachment", "added_inertia_kgm2", "backlash_rad", "gear_stiffness_nm_per_rad",
                     "gear_damping_nm_s_per_rad"})
      design.erase(key);  // the nominal plant is rigid, without attachment or schedule
    t.insert("design_plant", std::move(design));
  }
  std::ostringstream os;
  os << "# " << run_label(sw, run, values) << " of " << sw.source << " (" << sw.hash << ")\n" << t << "\n";
  return os.str();
}

}  // namespace dcservo::io
