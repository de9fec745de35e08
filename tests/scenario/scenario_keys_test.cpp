// Every key of `dcservo keys` reaches the parameters it names, and nothing
// else: for each row of the schema, a scenario that sets the key to an
// allowed value other than its default loads into structs that differ from
// the defaults' exactly at that key (read back through the same field lists,
// so a key the loader dropped, or wrote into another member, fails here).
// Keys written where they do not apply are refused with FILE:LINE:COL.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/scenario/scenario_sections.hpp"

namespace dcservo::io {
namespace {

bool has_word(std::string_view list, std::string_view word) {
  return ("|" + std::string(list) + "|").find("|" + std::string(word) + "|") != std::string::npos;
}

std::string first_of(std::string_view applies, std::initializer_list<const char*> words, const char* otherwise) {
  for (const char* w : words)
    if (has_word(applies, w)) return w;
  return otherwise;
}

/// Values of every key, read back through the field lists: "section.key (applies)" → numbers.
using Values = std::map<std::string, std::vector<double>>;

template <typename Obj, typename Tuple>
void collect(Values& out, const std::string& section, const Obj& obj, const Tuple& list) {
  walk_fields(obj, list, {}, [&](const KeyView& v, const auto& m) {
    if (v.key.empty() || v.count < 0) return;
    using M = std::decay_t<decltype(m)>;
    std::vector<double> x;
    if constexpr (IsStdArray<M>::value) {
      const int n = v.count > 0 ? v.count : int(m.size());
      for (int e = 0; e < n; ++e) x.push_back(double(m[std::size_t(v.first + e)]));
    } else if constexpr (std::is_same_v<M, std::string>) {
      x.push_back(double(std::hash<std::string>{}(m)));
    } else if constexpr (std::is_arithmetic_v<M> || std::is_enum_v<M>) {
      x.push_back(double(m));
    }
    out[section + "." + std::string(v.key) + " (" + std::string(v.applies) + ")"] = x;
  }, [&](std::string_view name, const auto& sub, const std::string&) {
    collect(out, section + "." + std::string(name), sub, fields_of<std::decay_t<decltype(sub)>>());
  });
}

Values values_of(const Scenario& sc) {
  Values v;
  collect(v, "", sc, section_fields(TopSection{}));
  collect(v, "plant", sc, section_fields(PlantSection{}));
  collect(v, "sensor", sc.sensor, fields_of<SensorSpec>());
  const ReferenceSpec ref{sc.reference.component(0), sc.reference.offset_rad()};
  collect(v, "reference", ref, fields_of<ReferenceSpec>());
  if (sc.reference.size() > 1) collect(v, "reference.add", sc.reference.component(1), fields_of<ReferenceComponent<double>>());
  collect(v, "controller", controller_keys(sc.controllers.at(0)), fields_of<ControllerKeys>());
  for (const auto& change : sc.schedule) collect(v, "plant.schedule", change.parameters, fields_of<MotorParameters<double>>());
  for (const auto& f : sc.sensor.faults)
    v["sensor.fault"] = {double(f.first_sample), double(f.sample_count), double(f.kind), double(f.signal), f.angle_offset_rad};
  if (!sc.schedule.empty()) {
    v["plant.schedule.at_s"] = {sc.schedule[0].at_s};
    v["plant.schedule.inertia"] = {sc.schedule[0].parameters.inertia_kgm2};
  }
  return v;
}

std::string toml_number(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  std::string s = os.str();
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// Allowed values other than the default, most natural first.
std::vector<std::string> other_values(const KeySpec& s) {
  std::vector<std::string> out;
  if (s.kind == ValueKind::boolean) return {s.default_number != 0 ? "false" : "true"};
  if (s.kind == ValueKind::string) {
    if (s.choices.empty()) return {"\"another name\""};
    std::string c(s.choices);
    std::size_t start = 0;
    while (start <= c.size()) {
      const std::size_t end = std::min(c.find('|', start), c.size());
      const std::string w = c.substr(start, end - start);
      if (w != s.default_text) out.push_back("\"" + w + "\"");
      start = end + 1;
    }
    return out;
  }
  const Range r{s.min, s.max, s.min_open, s.max_open};
  const bool unset = !s.default_text.empty();  // "(unchanged)", "(required)"
  auto candidates = [&](double d) {
    std::vector<double> xs;
    for (double x : {d * 0.5, d + 1.0, d * 2.0, 0.5 * (s.min + s.max), 0.25, 3.0, s.min + 1.0, 1e-4, 1e-6}) {
      if (s.kind == ValueKind::integer) x = std::round(x);
      if (std::isfinite(x) && r.contains(x) && (unset || x != d)) xs.push_back(x);
    }
    return xs;
  };
  const auto first = candidates(unset ? 1.0 : s.default_number);
  const auto second = candidates(unset ? 1.0 : s.default_second);
  for (std::size_t n = 0; n < first.size(); ++n) {
    if (s.kind == ValueKind::integer) out.push_back(std::to_string(std::int64_t(first[n])));
    else if (s.kind == ValueKind::number_pair && n < second.size())
      out.push_back("[" + toml_number(first[n]) + ", " + toml_number(second[n]) + "]");
    else out.push_back(toml_number(first[n]));
  }
  return out;
}

/// A scenario where key `s` applies, with `line` (the key and its value) in
/// its table; an empty line gives the scenario without it. The tables of
/// arrays are present only when the key is theirs.
std::string scenario_for(const KeySpec& s, const std::string& line) {
  const std::string_view a = s.applies_to, sec = s.section;
  std::string type = first_of(a, {"pid", "lqr", "smc-fixed", "smc-adaptive"}, "smc-adaptive");
  const std::string method = first_of(a, {"method=paper", "method=robust"}, "method=paper").substr(7);
  const std::string model = first_of(a, {"encoder"}, "ideal");
  const std::string shape = first_of(a, {"ramp", "sine", "step"}, "ramp");
  const std::string kind = first_of(a, {"nan", "inf", "-inf", "stuck", "glitch"}, "nan");
  // The context's own line for a selector or required key, unless the key itself is set.
  auto context = [&](std::string_view section, std::string_view key, const std::string& value) {
    return (sec == section && s.key == key && !line.empty()) ? std::string() : std::string(key) + " = " + value + "\n";
  };
  auto mine = [&](std::string_view section) { return sec == section ? line : std::string(); };
  std::string t = mine("");
  t += "[plant]\n" + mine("plant");
  if (sec == "plant.schedule") t += "[[plant.schedule]]\n" + context(sec, "at_s", "2.0") + line;
  t += "[sensor]\n" + context("sensor", "model", "\"" + model + "\"") + mine("sensor");
  if (sec == "sensor.fault")
    t += "[[sensor.fault]]\n" + context(sec, "at_s", "2.0") + context(sec, "kind", "\"" + kind + "\"") + line;
  t += "[reference]\n" + context("reference", "type", "\"" + shape + "\"") + mine("reference");
  if (sec == "reference.add") t += "[[reference.add]]\n" + context(sec, "type", "\"" + shape + "\"") + line;
  t += "[[controller]]\n" + context("controller", "type", "\"" + type + "\"") + mine("controller");
  if (type.starts_with("smc"))
    t += "[controller.estimator]\n" + context("controller.estimator", "method", "\"" + method + "\"") +
         mine("controller.estimator");
  return t;
}

TEST(ScenarioKeys, EveryKeyChangesExactlyTheParametersItNames) {
  int checked = 0;
  // Keys this property does not reach yet (values_of reads the plant, sensor, reference components and
  // controllers, not the [driver], datasheet, drivetrain-mode or move/table structs; the drivetrain modes are
  // refused until they are simulated). Each has its own tests: driver_test, drivetrain_test,
  // motion_profile_test, move_scenario_test, self_tuning_test.
  const auto not_covered = [](const KeySpec& s) {
    const std::string section(s.section), key(s.key);
    if (section == "driver" || section == "plant.datasheet" || section == "reference.waypoint") return true;
    if (section.rfind("design_plant", 0) == 0) return true;  // [plant]'s keys again: drivetrain_test, NominalPlant
    if (section == "plant" && (key == "backlash_rad" || key == "gear_stiffness_nm_per_rad" || key == "gear_damping_nm_s_per_rad"))
      return true;
    if (section == "reference" && (key.rfind("max_", 0) == 0 || key == "path" || key == "settling_band_fraction")) return true;
    return section == "controller" && key == "reaching_time_s";
  };
  for (const KeySpec& s : scenario_schema()) {
    if (not_covered(s)) continue;
    const std::string id = std::string(s.section) + "." + std::string(s.key) + " (" + std::string(s.applies_to) + ")";
    SCOPED_TRACE(id);
    const Values base = values_of(load_scenario_string(scenario_for(s, ""), "key.toml"));
    bool done = false;
    std::string last_error;
    for (const std::string& value : other_values(s)) {
      Scenario sc;
      try {
        sc = load_scenario_string(scenario_for(s, std::string(s.key) + " = " + value + "\n"), "key.toml");
      } catch (const ConfigError& e) {
        last_error = e.what();  // an allowed value that breaks a rule between keys: try the next
        continue;
      }
      const Values now = values_of(sc);
      std::vector<std::string> changed;
      for (const auto& [k, v] : now)
        if (base.count(k) == 0 || base.at(k) != v) changed.push_back(k);
      if (changed.empty()) {
        last_error = std::string(s.key) + " = " + value + " changed nothing";
        continue;
      }
      const std::string prefix = std::string(s.section) + "." + std::string(s.key) + " (";
      const bool grouped = s.section == "plant.schedule" || s.section == "sensor.fault";
      for (const auto& k : changed) {
        // (a controller's default name is its type: the one derived value a key changes besides its own)
        // (a preset is the defaults of the other [plant] keys: it changes those it sets)
        const bool preset_default = s.section == "plant" && s.key == "preset" && k.rfind("plant.", 0) == 0;
        if (!grouped && !preset_default &&
            !(s.section == "controller" && s.key == "type" && k.rfind("controller.name (", 0) == 0)) {
          EXPECT_EQ(k.rfind(prefix, 0), 0u) << s.key << " = " << value << " also changed " << k;
        }
      }
      done = true;
      ++checked;
      break;
    }
    if (!done && s.key != "preset") ADD_FAILURE() << "no other allowed value loads; last error: " << last_error;
  }
  EXPECT_GT(checked, 80);
}

TEST(ScenarioKeys, KeysThatDoNotApplyAreRefusedWithTheirLine) {
  struct Case {
    std::string toml, where;
  };
  const std::string pid = "[[controller]]\ntype = \"pid\"\n";
  for (const Case& c : std::vector<Case>{
           {"[sensor]\ncounts_per_rev = 1024\n" + pid, "bad.toml:2:1: key 'sensor.counts_per_rev': does not apply to sensor model 'ideal'"},
           {"[reference]\ntype = \"sine\"\nrise_time_s = 0.1\n" + pid, "bad.toml:3:1: key 'reference.rise_time_s': does not apply to reference type 'sine'"},
           {"[[sensor.fault]]\nat_s = 1.0\nkind = \"stuck\"\nsignal = \"angle\"\n" + pid, "bad.toml:4:1: key 'sensor.fault.signal'"},
           {pid + "c = 3.0\n", "bad.toml:3:1: key 'controller.c': does not apply to controller type 'pid'"},
           {"[[controller]]\ntype = \"smc-adaptive\"\nrho = 3.0\n", "bad.toml:3:1: key 'controller.rho'"},
       }) {
    try {
      (void)load_scenario_string(c.toml, "bad.toml");
      ADD_FAILURE() << "loaded: " << c.toml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.where), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioKeys, EnumTablesRoundTripAndRefuseUnknownText) {
  for (const auto& e : enum_table(EnumTag<ControllerType>{})) EXPECT_EQ(enum_from_text<ControllerType>(e.text), e.value);
  for (const auto& e : enum_table(EnumTag<Integrator>{})) EXPECT_EQ(enum_text(e.value), e.text);
  EXPECT_FALSE(enum_from_text<Integrator>("euler").has_value());
  EXPECT_FALSE(enum_from_text<EstimatorMethod>("").has_value());
  EXPECT_EQ(enum_text(SensorFaultKind::neg_inf), "-inf");
}

}  // namespace
}  // namespace dcservo::io
