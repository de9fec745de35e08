// Scenario loading: toml++ parse, then one reader per section, each reading
// its table through the field lists of the parameter structs (table_reader.hpp),
// then the rules between keys (check_relations). Every failure is a
// ConfigError naming file, line, key and the allowed values.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "dcservo/continuous_riccati.hpp"
#include "dcservo/io/config_error.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/scenario_limits.hpp"
#include "dcservo/io/scenario_sections.hpp"
#include "scenario_toml.hpp"
#include "table_reader.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

double PlantInertia::total(Attachment attachment) const noexcept {
  const double hub = 0.5 * hub_mass_kg * std::pow(hub_radius_m, 2);
  const double disk = 0.5 * disk_mass_kg * std::pow(disk_radius_m, 2);
  return rotor_inertia_kgm2 + hub + (attachment == Attachment::disk ? disk : 0.0) + added_inertia_kgm2;
}

LoopSettings<double> Scenario::loop_settings() const noexcept {
  LoopSettings<double> s;
  s.duration_s = duration_s;
  s.sample_time_s = sample_time_s;
  s.substeps = substeps;
  s.integrator = integrator;
  s.motor = motor;
  s.jitter_max_s = sensor.jitter_max_s;
  s.jitter_seed = sensor.jitter_seed;
  return s;
}

namespace {

using detail::number_text;
using detail::violation_text;
using detail::TableReader;

const toml::table kEmpty;
constexpr auto kNothing = [](auto&) {};

/// Where each part of a loaded scenario was written, for the messages of check_relations.
struct Places {
  const TableReader* top = nullptr;
  std::vector<TableReader> schedule, faults, controllers, estimators;
};

/// A rule between keys broken: the section's reader (or none), the key, the problem.
using Fail = std::function<void(const TableReader*, std::string_view key, const std::string& problem)>;


// ---------------------------------------------------------------- one reader per section

void read_plant(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("plant");
  TableReader plant(sc.source, t ? *t : kEmpty, "plant");
  plant.read(sc, section_fields(PlantSection{}), {"schedule"}, {}, kNothing);
  sc.motor.inertia_kgm2 = sc.inertia.total(sc.attachment);

  struct Pending { double at; const toml::table* table; };
  std::vector<Pending> pending;
  for (const toml::table* e : plant.table_array("schedule")) {
    TableReader ev(sc.source, *e, "plant.schedule");
    ScheduleTime when;
    ev.read(when, fields_of<ScheduleTime>(), {kScheduleKeys.begin(), kScheduleKeys.end()}, {"at_s"}, kNothing);  // the changes: below, in time order
    if (when.at_s >= sc.duration_s)
      ev.fail("at_s", "at or beyond duration_s = " + number_text(sc.duration_s) + ": never applied (allowed: at_s < duration_s)");
    pending.push_back({when.at_s, e});
  }
  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) { return a.at < b.at; });
  Scenario current = sc;
  for (const Pending& p : pending) {
    TableReader ev(sc.source, *p.table, "plant.schedule");
    walk_fields(current, section_fields(PlantSection{}), {}, [&](const KeyView& v, auto& m) {
      for (auto k : kScheduleKeys)
        if (k == v.key && ev.has(k)) ev.read_value(v, m);
    }, [](auto&&...) {});
    current.motor.inertia_kgm2 = current.inertia.total(current.attachment);
    sc.schedule.push_back({p.at, current.motor});
  }
}

void read_sensor(const TableReader& top, Scenario& sc, Places& places) {
  const toml::table* t = top.subtable("sensor");
  TableReader sensor(sc.source, t ? *t : kEmpty, "sensor");
  sensor.read(sc.sensor, fields_of<SensorSpec>(), {"fault"}, {}, kNothing);
  if (!(sc.sensor.jitter_max_s < 0.5 * sc.sample_time_s))
    sensor.fail("jitter_s", "value " + number_text(sc.sensor.jitter_max_s) +
                                " out of range (allowed: number in [0, " + number_text(0.5 * sc.sample_time_s) +
                                "), below sample_time_s/2)");
  const double count_rad = 6.283185307179586 / double(sc.sensor.encoder.counts_per_rev);
  for (const toml::table* e : sensor.table_array("fault")) {
    TableReader& f = places.faults.emplace_back(sc.source, *e, "sensor.fault", sensor.selectors());
    FaultSpec spec;
    f.read(spec, fields_of<FaultSpec>(), {}, {"at_s", "kind"}, kNothing);
    if (spec.at_s >= sc.duration_s) f.fail("at_s", "not before duration_s = " + number_text(sc.duration_s));
    SensorFault fault;
    fault.first_sample = std::uint64_t(std::ceil(spec.at_s / sc.sample_time_s - 1e-9));
    const double samples = std::round(spec.duration_s / sc.sample_time_s);
    fault.sample_count = samples < 1.0 ? 1u : (samples > 1e15 ? std::uint64_t(1e15) : std::uint64_t(samples));
    fault.kind = spec.kind;
    fault.signal = spec.signal;
    fault.angle_offset_rad = spec.glitch_counts * count_rad;
    sc.sensor.faults.push_back(fault);
  }
  std::stable_sort(sc.sensor.faults.begin(), sc.sensor.faults.end(),
                   [](const SensorFault& a, const SensorFault& b) { return a.first_sample < b.first_sample; });
}

void read_reference(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("reference");
  TableReader ref(sc.source, t ? *t : kEmpty, "reference");
  ReferenceSpec spec;
  ref.read(spec, fields_of<ReferenceSpec>(), {"add"}, {}, kNothing);
  sc.reference_type = spec.component.kind;
  sc.reference = Reference<double>(spec.component, spec.offset_rad);
  for (const toml::table* e : ref.table_array("add")) {
    TableReader add(sc.source, *e, "reference.add");
    ReferenceComponent<double> c;
    add.read(c, fields_of<ReferenceComponent<double>>(), {}, {"type"}, kNothing);
    if (!sc.reference.add(c))
      add.fail_at(e->source(), "type", "too many components (allowed: at most " +
                                           std::to_string(Reference<double>::kMaxComponents) + " in all)");
  }
}

void read_controllers(const TableReader& top, const toml::table& root, Scenario& sc, Places& places) {
  const auto tables = top.table_array("controller");
  if (tables.empty()) top.fail_at(root.source(), "controller", "no [[controller]] table (allowed: one or more)");
  std::set<std::string> names;
  std::map<std::string, int> next_suffix;  // per type: default names stay linear in the count
  ControllerFileNames files;               // scenario_limits.hpp: names map one-to-one to CSVs
  for (const toml::table* t : tables) {
    TableReader& c = places.controllers.emplace_back(sc.source, *t, "controller");
    ControllerKeys keys;
    c.read(keys, fields_of<ControllerKeys>(), {}, {"type"}, [](ControllerKeys& k) {
      k.smc.mode = k.type == ControllerType::smc_fixed ? SwitchingGainMode::fixed : SwitchingGainMode::adaptive;
    });
    keys.pid.voltage_limit_v = sc.motor.voltage_limit_v;
    ControllerSpec spec = controller_spec(keys);
    const std::string type(enum_text(keys.type));
    if (c.has("name")) {
      if (spec.name.empty()) c.fail("name", "must not be empty");
      if (names.count(spec.name)) c.fail("name", "'" + spec.name + "' is used by another controller (names must be unique)");
    } else {
      spec.name = type;
      int& n = next_suffix.try_emplace(type, 2).first->second;
      for (; names.count(spec.name); ++n) spec.name = type + "-" + std::to_string(n);
    }
    names.insert(spec.name);
    const toml::node* name_node = t->get("name");
    if (const auto clash = files.add(spec.name, int((name_node ? name_node->source() : t->source()).begin.line)))
      c.fail("name", *clash);
    const toml::table* est = c.subtable("estimator");
    places.estimators.emplace_back(sc.source, est ? *est : kEmpty, "controller.estimator", c.selectors());
    sc.controllers.push_back(std::move(spec));
  }
}

/// integrator = "auto": exact ZOH where the plant is piecewise linear over the sample somewhere (no
/// friction, or stick-slip friction) and there is no jitter.
void resolve_integrator(Scenario& sc) {
  switch (sc.integrator_choice) {
    case IntegratorChoice::rk4: sc.integrator = Integrator::rk4; return;
    case IntegratorChoice::exact_zoh: sc.integrator = Integrator::exact_zoh; return;
    case IntegratorChoice::automatic: break;
  }
  bool linear_somewhere = DcMotor<double>::is_piecewise_linear(sc.motor);
  for (const auto& ev : sc.schedule)
    linear_somewhere = linear_somewhere || DcMotor<double>::is_piecewise_linear(ev.parameters);
  sc.integrator = sc.sensor.jitter_max_s > 0.0 || !linear_somewhere ? Integrator::rk4 : Integrator::exact_zoh;
}

// ---------------------------------------------------------------- rules between keys

void check_stability(const Scenario& sc, const MotorParameters<double>& m, const std::string& when,
                     const TableReader* top, const Fail& fail) {
  if (sc.integrator == Integrator::exact_zoh && DcMotor<double>::is_piecewise_linear(m)) return;  // no step limit
  if (DcMotor<double>::is_step_stable(m, sc.sample_time_s, sc.substeps)) return;
  const double ratio = m.stiffest_rate_per_s() * sc.sample_time_s / sc.substeps;
  fail(top, "substeps",
       "RK4 would be unstable" + when + ": r·Ts/substeps = " + number_text(ratio) +
           " > 2.5 with r = max(R/L, (b + τ_c/ω_ε)/J) (τ_c/ω_ε with friction_model = \"smooth\" only) = " + number_text(m.stiffest_rate_per_s()) +
           " 1/s (allowed: substeps ≥ " + std::to_string(DcMotor<double>::min_stable_substeps(m, sc.sample_time_s)) +
           ")");
}

/// Every rule between keys of a scenario, in one place: duration and Ts,
/// the plant (every member in range, RK4 stability before and after each
/// change), each controller's parameters (check(), LQR solvable) and the
/// robust filters' λ·Ts ≤ 1.
void check_relations(Scenario& sc, const Places& at, const Fail& fail) {
  if (sc.duration_s < sc.sample_time_s)
    fail(at.top, "duration_s", "shorter than one sample (sample_time_s = " + number_text(sc.sample_time_s) + ")");
  if (const Violation v = check(sc.motor); !v.ok()) fail(at.top, "plant", "plant." + std::string(v.key) + ": " + violation_text(v));
  check_stability(sc, sc.motor, "", at.top, fail);
  for (const auto& change : sc.schedule)
    check_stability(sc, change.parameters, " after the change at " + number_text(change.at_s) + " s", at.top, fail);
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    ControllerSpec& spec = sc.controllers[n];
    const TableReader* c = n < at.controllers.size() ? &at.controllers[n] : nullptr;
    const TableReader* e = n < at.estimators.size() ? &at.estimators[n] : nullptr;
    if (LqrSpec* lqr = spec.lqr()) {
      try {
        lqr->gains = nominal_lqr(lqr->weights, sc.source);
      } catch (const ConfigError& err) {
        fail(c, c && c->has("q") ? "q" : "r_weight", err.problem());
      }
      continue;
    }
    if (const PidParameters<double>* pid = spec.pid()) {
      if (const Violation v = check(*pid); !v.ok()) fail(c, v.key, violation_text(v));
      continue;
    }
    const SlidingModeParameters<double>& smc = *spec.smc();
    const auto& est = smc.estimator;
    if (const Violation v = check(est); !v.ok()) fail(e, v.key, violation_text(v));
    if (const Violation v = check(smc); !v.ok()) fail(c, v.key, violation_text(v));
    if (est.method != EstimatorMethod::robust) continue;
    const double ts = sc.sample_time_s;
    const auto& rb = est.robust;
    if (!(rb.load_filter_bandwidth_rad_per_s * ts <= 1.0))
      fail(e, "load_filter_bandwidth_rad_per_s",
           "λ_d·Ts = " + number_text(rb.load_filter_bandwidth_rad_per_s * ts) +
               " is too large (allowed: λ_d ≤ 1/sample_time_s = " + number_text(1.0 / ts) + ")");
    if (!(rb.change_memory_s >= ts))
      fail(e, "change_memory_s", "must be ≥ sample_time_s = " + number_text(ts));
    if (!(rb.filter_bandwidth_rad_per_s * ts <= 1.0))
      fail(e, "filter_bandwidth_rad_per_s",
           "λ_f·Ts = " + number_text(rb.filter_bandwidth_rad_per_s * ts) +
               " is too large (allowed: λ_f ≤ 1/sample_time_s = " + number_text(1.0 / ts) + ")");
  }
}

/// `substeps = "auto"`: the smallest count that RK4's step limit accepts on every plant segment
/// (check_stability's criterion), at least 1; a count beyond the key's range is refused there.
void resolve_auto_substeps(Scenario& sc) {
  long long need = DcMotor<double>::min_stable_substeps(sc.motor, sc.sample_time_s);
  for (const auto& ev : sc.schedule)
    need = std::max<long long>(need, DcMotor<double>::min_stable_substeps(ev.parameters, sc.sample_time_s));
  sc.substeps = int(std::clamp<long long>(need, 1, 100000));
}

Scenario parse(const toml::table& given_root, const std::string& file) {
  Scenario sc;
  sc.source = file;
  // substeps = "auto" is read here; the field list reads the integer form.
  bool auto_substeps = false;
  toml::table trimmed;
  const toml::table* root_ptr = &given_root;
  if (const toml::node* n = given_root.get("substeps"); n != nullptr && n->is_string()) {
    if (n->as_string()->get() != "auto")
      throw ConfigError(file, int(n->source().begin.line), int(n->source().begin.column), "substeps",
                        "'" + safe_text(n->as_string()->get()) + "' is not allowed (allowed: integer in [1, 100000], or \"auto\")");
    auto_substeps = true;
    trimmed = given_root;
    trimmed.erase("substeps");
    root_ptr = &trimmed;
  }
  const toml::table& root = *root_ptr;
  TableReader top(file, root, "");
  // `extends` is resolved before (scenario_extends.cpp); listed so that a typo of it gets a suggestion.
  top.read(sc, section_fields(TopSection{}), {"plant", "sensor", "reference", "controller", "extends"}, {}, kNothing);
  if (!top.has("name")) sc.name = file;
  Places places;
  places.top = &top;
  read_plant(top, sc);
  read_sensor(top, sc, places);
  resolve_integrator(sc);
  if (auto_substeps) resolve_auto_substeps(sc);
  read_reference(top, sc);
  read_controllers(top, root, sc, places);
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    SlidingModeParameters<double>* smc = sc.controllers[n].smc();
    if (smc == nullptr) continue;
    places.estimators[n].read(smc->estimator, fields_of<EstimatorParameters<double>>(), {}, {}, kNothing,
                              "smc-fixed|smc-adaptive");
  }
  check_relations(sc, places, [](const TableReader* r, std::string_view key, const std::string& problem) {
    if (r == nullptr) throw ConfigError("", 0, 0, std::string(key), problem);
    r->fail(key, problem);
  });
  return sc;
}

}  // namespace

ControllerSpec controller_spec(const ControllerKeys& keys) {
  ControllerSpec spec;
  spec.name = keys.name;
  switch (keys.type) {
    case ControllerType::pid: spec.parameters = keys.pid; break;
    case ControllerType::lqr: spec.parameters = LqrSpec{keys.lqr_weights, {}}; break;
    case ControllerType::smc_fixed:
    case ControllerType::smc_adaptive: spec.parameters = keys.smc; break;
  }
  return spec;
}

ControllerKeys controller_keys(const ControllerSpec& spec) {
  ControllerKeys keys;
  keys.type = spec.type();
  keys.name = spec.name;
  if (const auto* p = spec.pid()) keys.pid = *p;
  if (const auto* p = spec.lqr()) keys.lqr_weights = p->weights;
  if (const auto* p = spec.smc()) keys.smc = *p;
  return keys;
}

LqrParameters<double> nominal_lqr(const LqrWeights<double>& w, const std::string& source) {
  const double jn = qube_servo_2_inertia_kgm2(Attachment::none);
  const double an = QubeServo2::torque_constant_nm_per_a * QubeServo2::backemf_constant_v_s_per_rad /
                    (jn * QubeServo2::resistance_ohm);
  const double bn = QubeServo2::torque_constant_nm_per_a / (jn * QubeServo2::resistance_ohm);
  const auto sol = paper_error_model_lqr(an, bn, w.q[0], w.q[1], w.r_weight);
  if (!sol.ok) throw ConfigError(source, 0, 0, "controller.q", "the Riccati equation has no stabilising solution");
  LqrParameters<double> p;
  p.gain = {sol.k(0, 0), sol.k(0, 1)};
  p.nominal_a_per_s = an;
  p.nominal_b = bn;
  return p;
}

Scenario load_scenario_table(const toml::table& root, const std::string& source_name) {
  return parse(root, source_name);
}

namespace {
Scenario load_text(std::string_view text, const std::string& source_name, const fs::path& location, ExtendsPolicy extends) {
  const ScenarioDocument doc = parse_scenario_toml(text, source_name, location, extends);
  Scenario sc = parse(doc.root, source_name);
  sc.toml_text = scenario_text(doc, text);
  validate(sc);
  return sc;
}
}  // namespace

Scenario load_scenario_string(std::string_view text, const std::string& source_name, ExtendsPolicy extends) {
  return load_text(text, source_name, fs::path(source_name), extends);
}

std::string read_scenario_file(const fs::path& path) {
  check_scenario_file(path.string());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(display_path(path), 0, 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Scenario load_scenario_file(const std::string& path) {
  return load_text(read_scenario_file(path), display_path(path), fs::path(path), ExtendsPolicy::resolve);
}

void validate(const Scenario& s) {
  check_scenario_limits(s);  // scenario_limits.hpp: sizes, derived quantities, schedule, stability
  if (!(s.sample_time_s > 0)) throw ConfigError(s.source, 0, 0, "sample_time_s", "must be > 0");
  if (s.controllers.empty()) throw ConfigError(s.source, 0, 0, "controller", "no controller");
  Scenario copy = s;
  check_relations(copy, Places{}, [&](const TableReader*, std::string_view key, const std::string& problem) {
    throw ConfigError(s.source, 0, 0, std::string(key), problem);
  });
}

}  // namespace dcservo::io
