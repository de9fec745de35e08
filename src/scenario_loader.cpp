// Scenario loading: toml++ parse, schema-driven validation, resolution into
// the core's parameter types. Every failure is a ConfigError naming file,
// line, key and the allowed values.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "dcservo/continuous_riccati.hpp"
#include "dcservo/io/config_error.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/did_you_mean.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/scenario_limits.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "scenario_toml.hpp"

namespace dcservo::io {

std::string_view to_string(ControllerType t) noexcept {
  switch (t) {
    case ControllerType::smc_fixed: return "smc-fixed";
    case ControllerType::smc_adaptive: return "smc-adaptive";
    case ControllerType::pid: return "pid";
    case ControllerType::lqr: return "lqr";
  }
  return "?";
}
std::string_view to_string(SensorModel m) noexcept { return m == SensorModel::ideal ? "ideal" : "encoder"; }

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

bool in_bar_list(std::string_view list, std::string_view word) {
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find('|', start), list.size());
    if (list.substr(start, end - start) == word) return true;
    start = end + 1;
  }
  return false;
}

std::string number_text(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

/// Reads one TOML table against the schema entries of one section.
class SectionReader {
 public:
  SectionReader(const std::string& file, const toml::table& table, std::string section,
                std::string controller_type = {})
      : file_(file), table_(table), section_(std::move(section)), controller_type_(std::move(controller_type)) {}

  [[noreturn]] void fail_at(const toml::source_region& where, std::string_view key, const std::string& problem) const {
    throw ConfigError(file_, int(where.begin.line), int(where.begin.column), path(key), problem);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& problem) const {
    if (const toml::node* n = table_.get(key)) fail_at(n->source(), key, problem);
    fail_at(table_.source(), key, problem);
  }
  std::string path(std::string_view key) const {
    return section_.empty() ? std::string(key) : section_ + "." + std::string(key);
  }

  /// Every key must be in the schema (or a listed sub-table) and apply to the controller type.
  void check_keys(std::initializer_list<std::string_view> subtables = {}) const {
    for (auto&& [k, v] : table_) {
      const std::string_view key = k.str();
      if (std::find(subtables.begin(), subtables.end(), key) != subtables.end()) continue;
      const KeySpec* spec = find_key(section_, key);
      if (spec == nullptr) {
        std::string known;
        std::vector<std::string_view> names(subtables);
        for (const auto& s : scenario_schema())
          if (s.section == section_) {
            known += (known.empty() ? "" : ", ") + std::string(s.key);
            names.push_back(s.key);
          }
        for (auto sub : subtables) known += ", " + std::string(sub);
        throw ConfigError(file_, int(k.source().begin.line), int(k.source().begin.column), path(key),
                          "unknown key" + did_you_mean(key, names) + " (known here: " + known + ")");
      }
      if (!spec->applies_to.empty() && !controller_type_.empty() && !in_bar_list(spec->applies_to, controller_type_))
        throw ConfigError(file_, int(k.source().begin.line), int(k.source().begin.column), path(key),
                          "does not apply to controller type '" + controller_type_ + "' (applies to: " +
                              bar_list(spec->applies_to) + ")");
    }
  }

  const KeySpec& spec(std::string_view key) const {
    const KeySpec* s = find_key(section_, key);
    if (s == nullptr) throw std::logic_error("schema has no key " + path(key));
    return *s;
  }
  bool has(std::string_view key) const { return table_.contains(key); }

  double number(std::string_view key) const {
    const KeySpec& s = spec(key);
    const toml::node* n = table_.get(key);
    if (n == nullptr) return s.default_number;
    return checked_number(s, *n, key);
  }
  std::int64_t integer(std::string_view key) const {
    const KeySpec& s = spec(key);
    const toml::node* n = table_.get(key);
    if (n == nullptr) return std::int64_t(s.default_number);
    if (!n->is_integer()) fail(key, "expected an integer, got " + type_name(*n) + " (allowed: " + allowed_text(s) + ")");
    const std::int64_t x = n->as_integer()->get();
    if (double(x) < s.min || double(x) > s.max)
      fail(key, "value " + std::to_string(x) + " out of range (allowed: " + allowed_text(s) + ")");
    return x;
  }
  bool boolean(std::string_view key) const {
    const KeySpec& s = spec(key);
    const toml::node* n = table_.get(key);
    if (n == nullptr) return s.default_number != 0.0;
    if (!n->is_boolean()) fail(key, "expected true or false, got " + type_name(*n));
    return n->as_boolean()->get();
  }
  std::string string(std::string_view key) const {
    const KeySpec& s = spec(key);
    const toml::node* n = table_.get(key);
    if (n == nullptr) {
      if (s.required) fail_at(table_.source(), key, "missing (allowed: " + allowed_text(s) + ")");
      return std::string(s.default_text);
    }
    if (!n->is_string()) fail(key, "expected a string, got " + type_name(*n) + " (allowed: " + allowed_text(s) + ")");
    std::string value = n->as_string()->get();
    if (!s.choices.empty() && !in_bar_list(s.choices, value))
      fail(key, "'" + value + "' is not allowed (allowed: " + allowed_text(s) + ")");
    return value;
  }
  std::array<double, 2> pair(std::string_view key) const {
    const KeySpec& s = spec(key);
    const toml::node* n = table_.get(key);
    if (n == nullptr) return {s.default_number, s.default_second};
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 2)
      fail(key, "expected an array of two numbers (allowed: " + allowed_text(s) + ")");
    return {checked_number(s, *a->get(0), key), checked_number(s, *a->get(1), key)};
  }
  const toml::table& table() const { return table_; }

 private:
  static std::string type_name(const toml::node& n) {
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
  double checked_number(const KeySpec& s, const toml::node& n, std::string_view key) const {
    double x = 0.0;
    if (n.is_integer()) x = double(n.as_integer()->get());
    else if (n.is_floating_point()) x = n.as_floating_point()->get();
    else fail_at(n.source(), key, "expected a number, got " + type_name(n) + " (allowed: " + allowed_text(s) + ")");
    if (!std::isfinite(x)) fail_at(n.source(), key, "value " + number_text(x) + " is not finite (allowed: " + allowed_text(s) + ")");
    const bool below = s.min_open ? !(x > s.min) : !(x >= s.min);
    const bool above = s.max_open ? !(x < s.max) : !(x <= s.max);
    if (below || above)
      fail_at(n.source(), key, "value " + number_text(x) + " out of range (allowed: " + allowed_text(s) + ")");
    return x;
  }

  const std::string& file_;
  const toml::table& table_;
  std::string section_;
  std::string controller_type_;
};

const toml::table* subtable(const SectionReader& parent, std::string_view key) {
  const toml::node* n = parent.table().get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) parent.fail(key, "expected a table [" + parent.path(key) + "]");
  return n->as_table();
}

std::vector<const toml::table*> table_array(const SectionReader& parent, std::string_view key) {
  std::vector<const toml::table*> out;
  const toml::node* n = parent.table().get(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr) parent.fail(key, "expected an array of tables [[" + parent.path(key) + "]]");
  for (const auto& e : *a) {
    if (!e.is_table()) parent.fail_at(e.source(), key, "expected an array of tables [[" + parent.path(key) + "]]");
    out.push_back(e.as_table());
  }
  return out;
}

Attachment parse_attachment(const std::string& s) { return s == "disk" ? Attachment::disk : Attachment::none; }

ReferenceComponent<double> read_component(const SectionReader& r) {
  ReferenceComponent<double> c;
  const std::string type = r.string("type");
  c.kind = type == "ramp" ? ReferenceKind::ramp : (type == "sine" ? ReferenceKind::sine : ReferenceKind::step);
  c.start_s = r.number("start_s");
  c.slope_rad_per_s = r.number("slope_rad_per_s");
  c.amplitude_rad = r.number("amplitude_rad");
  c.frequency_hz = r.number("frequency_hz");
  c.phase_rad = r.number("phase_rad");
  c.rise_time_s = r.number("rise_time_s");
  if (type == "step" && !r.has("amplitude_rad")) c.amplitude_rad = 1.0;  // a 1 rad step by default
  return c;
}

/// Physical inertia of the plant section's geometry with an attachment.
struct InertiaModel {
  double rotor = QubeServo2::rotor_inertia_kgm2, hub = QubeServo2::hub_inertia_kgm2,
         disk = QubeServo2::disk_inertia_kgm2, added = 0.0;
  Attachment attachment = Attachment::none;
  double total() const { return rotor + hub + (attachment == Attachment::disk ? disk : 0.0) + added; }
};

void check_stability(const std::string& file, const SectionReader& top, const MotorParameters<double>& m,
                     double ts, int substeps, Integrator integrator, const std::string& when) {
  if (integrator == Integrator::exact_zoh && DcMotor<double>::is_linear(m)) return;  // no step limit
  if (DcMotor<double>::is_step_stable(m, ts, substeps)) return;
  const double ratio = m.stiffest_rate_per_s() * ts / substeps;
  (void)file;
  top.fail("substeps", "RK4 would be unstable" + when + ": r·Ts/substeps = " + number_text(ratio) +
                           " > 2.5 with r = max(R/L, (b + τ_c/ω_ε)/J) = " + number_text(m.stiffest_rate_per_s()) + " 1/s (allowed: substeps ≥ " +
                           std::to_string(DcMotor<double>::min_stable_substeps(m, ts)) + ")");
}

Scenario parse(const toml::table& root, const std::string& file) {
  Scenario sc;
  sc.source = file;
  SectionReader top(file, root, "");
  top.check_keys({"plant", "sensor", "reference", "controller"});
  sc.name = top.has("name") ? top.string("name") : file;
  sc.duration_s = top.number("duration_s");
  sc.sample_time_s = top.number("sample_time_s");
  sc.substeps = int(top.integer("substeps"));
  const std::string integrator = top.string("integrator");
  sc.integrator = integrator == "rk4" ? Integrator::rk4 : Integrator::exact_zoh;  // auto: settled after [sensor]
  if (sc.duration_s < sc.sample_time_s)
    top.fail("duration_s", "shorter than one sample (sample_time_s = " + number_text(sc.sample_time_s) + ")");

  // [plant]
  static const toml::table kEmpty;
  const toml::table* plant_t = subtable(top, "plant");
  SectionReader plant(file, plant_t ? *plant_t : kEmpty, "plant");
  plant.check_keys({"schedule"});
  sc.preset = plant.string("preset");
  sc.attachment = parse_attachment(plant.string("attachment"));
  InertiaModel inertia;
  inertia.rotor = plant.number("rotor_inertia_kgm2");
  inertia.hub = 0.5 * plant.number("hub_mass_kg") * std::pow(plant.number("hub_radius_m"), 2);
  inertia.disk = 0.5 * plant.number("disk_mass_kg") * std::pow(plant.number("disk_radius_m"), 2);
  inertia.added = plant.number("added_inertia_kgm2");
  inertia.attachment = sc.attachment;
  MotorParameters<double>& m = sc.motor;
  m.resistance_ohm = plant.number("resistance_ohm");
  m.inductance_h = plant.number("inductance_h");
  m.torque_constant_nm_per_a = plant.number("torque_constant_nm_per_a");
  m.backemf_constant_v_s_per_rad = plant.number("backemf_constant_v_s_per_rad");
  m.inertia_kgm2 = inertia.total();
  m.viscous_friction_nm_s_per_rad = plant.number("viscous_friction_nm_s_per_rad");
  m.coulomb_friction_nm = plant.number("coulomb_friction_nm");
  m.coulomb_smoothing_rad_per_s = plant.number("coulomb_smoothing_rad_per_s");
  m.load_torque_nm = plant.number("load_torque_nm");
  m.voltage_limit_v = plant.number("voltage_limit_v");
  check_stability(file, top, m, sc.sample_time_s, sc.substeps, sc.integrator, "");

  // [[plant.schedule]]
  struct Pending { double at; const toml::table* table; };
  std::vector<Pending> pending;
  for (const toml::table* t : table_array(plant, "schedule")) {
    SectionReader ev(file, *t, "plant.schedule");
    ev.check_keys();
    if (!ev.has("at_s")) ev.fail_at(t->source(), "at_s", "missing (allowed: " + allowed_text(ev.spec("at_s")) + ")");
    const double at = ev.number("at_s");
    if (at >= sc.duration_s) ev.fail("at_s", "at or beyond duration_s = " + number_text(sc.duration_s) + ": never applied (allowed: at_s < duration_s)");
    pending.push_back({at, t});
  }
  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) { return a.at < b.at; });
  MotorParameters<double> current = m;
  for (const Pending& p : pending) {
    SectionReader ev(file, *p.table, "plant.schedule");
    if (ev.has("attachment")) inertia.attachment = parse_attachment(ev.string("attachment"));
    if (ev.has("added_inertia_kgm2")) inertia.added = ev.number("added_inertia_kgm2");
    current.inertia_kgm2 = inertia.total();
    if (ev.has("load_torque_nm")) current.load_torque_nm = ev.number("load_torque_nm");
    if (ev.has("voltage_limit_v")) current.voltage_limit_v = ev.number("voltage_limit_v");
    if (ev.has("viscous_friction_nm_s_per_rad"))
      current.viscous_friction_nm_s_per_rad = ev.number("viscous_friction_nm_s_per_rad");
    if (ev.has("coulomb_friction_nm")) current.coulomb_friction_nm = ev.number("coulomb_friction_nm");
    check_stability(file, top, current, sc.sample_time_s, sc.substeps, sc.integrator, " after the change at " + number_text(p.at) + " s");
    sc.schedule.push_back({p.at, current});
  }

  // [sensor]
  const toml::table* sensor_t = subtable(top, "sensor");
  SectionReader sensor(file, sensor_t ? *sensor_t : kEmpty, "sensor");
  sensor.check_keys({"fault"});
  sc.sensor.model = sensor.string("model") == "encoder" ? SensorModel::encoder : SensorModel::ideal;
  sc.sensor.encoder.counts_per_rev = int(sensor.integer("counts_per_rev"));
  sc.sensor.encoder.cutoff_rad_per_s = sensor.number("velocity_cutoff_rad_per_s");
  sc.sensor.encoder.noise_std_rad = sensor.number("noise_std_rad");
  sc.sensor.encoder.noise_seed = std::uint64_t(sensor.integer("noise_seed"));
  sc.sensor.jitter_max_s = sensor.number("jitter_s");
  if (!(sc.sensor.jitter_max_s < 0.5 * sc.sample_time_s))
    sensor.fail("jitter_s", "value " + number_text(sc.sensor.jitter_max_s) +
                                " out of range (allowed: number in [0, " + number_text(0.5 * sc.sample_time_s) +
                                "), below sample_time_s/2)");
  sc.sensor.jitter_seed = std::uint64_t(sensor.integer("jitter_seed"));
  if (integrator == "auto") {  // exact ZOH where the plant is linear over the sample (docs/model.md §1)
    bool linear_somewhere = DcMotor<double>::is_linear(m);
    for (const auto& ev : sc.schedule) linear_somewhere = linear_somewhere || DcMotor<double>::is_linear(ev.parameters);
    if (sc.sensor.jitter_max_s > 0.0 || !linear_somewhere) {
      sc.integrator = Integrator::rk4;
      check_stability(file, top, m, sc.sample_time_s, sc.substeps, sc.integrator, "");
      for (const auto& ev : sc.schedule)
        check_stability(file, top, ev.parameters, sc.sample_time_s, sc.substeps, sc.integrator,
                        " after the change at " + number_text(ev.at_s) + " s");
    }
  }

  // [[sensor.fault]]
  const double count_rad = 6.283185307179586 / double(sc.sensor.encoder.counts_per_rev);
  for (const toml::table* t : table_array(sensor, "fault")) {
    SectionReader f(file, *t, "sensor.fault");
    f.check_keys();
    if (!f.has("at_s")) f.fail_at(t->source(), "at_s", "missing (allowed: " + allowed_text(f.spec("at_s")) + ")");
    const double at = f.number("at_s");
    if (at >= sc.duration_s) f.fail("at_s", "not before duration_s = " + number_text(sc.duration_s));
    SensorFault fault;
    fault.first_sample = std::uint64_t(std::ceil(at / sc.sample_time_s - 1e-9));
    const double samples = std::round(f.number("duration_s") / sc.sample_time_s);
    fault.sample_count = samples < 1.0 ? 1u : (samples > 1e15 ? std::uint64_t(1e15) : std::uint64_t(samples));
    const std::string kind = f.string("kind");
    fault.kind = kind == "nan" ? SensorFaultKind::nan
               : kind == "inf" ? SensorFaultKind::inf
               : kind == "-inf" ? SensorFaultKind::neg_inf
               : kind == "stuck" ? SensorFaultKind::stuck : SensorFaultKind::glitch;
    const std::string signal = f.string("signal");
    fault.signal = signal == "angle" ? FaultSignal::angle : signal == "velocity" ? FaultSignal::velocity : FaultSignal::both;
    fault.angle_offset_rad = f.number("glitch_counts") * count_rad;
    if (kind == "glitch" && f.has("signal")) f.fail("signal", "does not apply to kind 'glitch' (it moves the angle)");
    if (kind != "glitch" && f.has("glitch_counts")) f.fail("glitch_counts", "applies to kind 'glitch' only");
    sc.sensor.faults.push_back(fault);
  }
  std::stable_sort(sc.sensor.faults.begin(), sc.sensor.faults.end(),
                   [](const SensorFault& a, const SensorFault& b) { return a.first_sample < b.first_sample; });

  // [reference] and [[reference.add]]
  const toml::table* ref_t = subtable(top, "reference");
  SectionReader ref(file, ref_t ? *ref_t : kEmpty, "reference");
  ref.check_keys({"add"});
  sc.reference_type = ref.string("type");
  sc.reference = Reference<double>(read_component(ref), ref.number("offset_rad"));
  for (const toml::table* t : table_array(ref, "add")) {
    SectionReader add(file, *t, "reference.add");
    add.check_keys();
    if (!sc.reference.add(read_component(add)))
      add.fail_at(t->source(), "type", "too many components (allowed: at most " +
                                           std::to_string(Reference<double>::kMaxComponents) + " in all)");
  }

  // [[controller]]
  const auto controllers = table_array(top, "controller");
  if (controllers.empty()) top.fail_at(root.source(), "controller", "no [[controller]] table (allowed: one or more)");
  std::set<std::string> names;
  std::map<std::string, int> next_suffix;  // per type: default names stay linear in the count
  ControllerFileNames files;               // scenario_limits.hpp: names map one-to-one to CSVs
  for (const toml::table* t : controllers) {
    SectionReader probe(file, *t, "controller");
    const std::string type = probe.string("type");
    SectionReader c(file, *t, "controller", type);
    c.check_keys({"estimator"});
    ControllerSpec spec;
    spec.type = type == "smc-fixed" ? ControllerType::smc_fixed
              : type == "smc-adaptive" ? ControllerType::smc_adaptive
              : type == "pid" ? ControllerType::pid : ControllerType::lqr;
    if (c.has("name")) {
      spec.name = c.string("name");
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
    switch (spec.type) {
      case ControllerType::pid:
        spec.pid.kp = c.number("kp");
        spec.pid.ki = c.number("ki");
        spec.pid.kd = c.number("kd");
        spec.pid.anti_windup = c.boolean("anti_windup");
        spec.pid.voltage_limit_v = m.voltage_limit_v;
        if (c.table().get("estimator")) c.fail("estimator", "does not apply to controller type 'pid'");
        break;
      case ControllerType::lqr: {
        spec.lqr_q = c.pair("q");
        spec.lqr_r_weight = c.number("r_weight");
        if (c.table().get("estimator")) c.fail("estimator", "does not apply to controller type 'lqr'");
        try {
          spec.lqr = nominal_lqr(spec.lqr_q, spec.lqr_r_weight, file);
        } catch (const ConfigError& e) {
          c.fail(c.has("q") ? "q" : "r_weight", e.problem());
        }
        break;
      }
      case ControllerType::smc_fixed:
      case ControllerType::smc_adaptive: {
        auto& p = spec.smc;
        p.mode = spec.type == ControllerType::smc_fixed ? SwitchingGainMode::fixed : SwitchingGainMode::adaptive;
        p.c = c.number("c");
        p.rho = c.number("rho");
        p.self_tuning.increase_ratio = c.number("r");
        p.self_tuning.reduction = c.number("alpha");
        p.self_tuning.rho_min = c.number("rho_min");
        const toml::table* est_t = subtable(c, "estimator");
        SectionReader est(file, est_t ? *est_t : kEmpty, "controller.estimator", type);
        est.check_keys();
        const std::string method = est.string("method");
        p.estimator.method = method == "robust" ? EstimatorMethod::robust : EstimatorMethod::paper;
        // A key documented "paper: …" or "robust: …" applies to that method only (one table).
        for (auto&& [k, v] : est.table()) {
          const KeySpec* ks = find_key("controller.estimator", k.str());
          if (ks == nullptr) continue;
          const bool paper_only = ks->doc.starts_with("paper:"), robust_only = ks->doc.starts_with("robust:");
          if ((paper_only && method != "paper") || (robust_only && method != "robust"))
            throw ConfigError(file, int(k.source().begin.line), int(k.source().begin.column),
                              "controller.estimator." + std::string(k.str()),
                              "does not apply to method '" + method + "' (applies to: " +
                                  (paper_only ? "paper" : "robust") + ")");
        }
        p.estimator.rls.forgetting = est.pair("forgetting");
        p.estimator.rls.initial_estimate = est.pair("initial_estimate");
        p.estimator.rls.initial_covariance = est.pair("initial_covariance");
        p.estimator.rls.covariance_max = est.pair("covariance_max");
        for (int n = 0; n < 2; ++n)
          if (p.estimator.rls.covariance_max[n] < p.estimator.rls.initial_covariance[n])
            est.fail(est.has("covariance_max") ? "covariance_max" : "initial_covariance",
                     "covariance_max must be ≥ initial_covariance (element " + std::to_string(n + 1) + ")");
        p.estimator.b_min = est.number("b_min");
        p.estimator.b_max = est.number("b_max");
        if (p.estimator.b_max < p.estimator.b_min) est.fail("b_max", "must be ≥ b_min = " + number_text(p.estimator.b_min));
        auto& rb = p.estimator.robust;
        rb.filter_bandwidth_rad_per_s = est.number("filter_bandwidth_rad_per_s");
        rb.forgetting = est.number("directional_forgetting");
        rb.initial_estimate = {p.estimator.rls.initial_estimate[0], p.estimator.rls.initial_estimate[1],
                               est.number("initial_load_estimate")};
        const auto prior = est.pair("prior_covariance");
        rb.initial_covariance = {prior[0], prior[1], est.number("load_prior_covariance")};
        rb.information_trace_max = est.number("information_trace_max");
        const auto a_bounds = est.pair("a_bounds");
        if (a_bounds[1] < a_bounds[0]) est.fail("a_bounds", "a_max must be ≥ a_min");
        rb.a_min = a_bounds[0];
        rb.a_max = a_bounds[1];
        rb.b_min = p.estimator.b_min;
        rb.b_max = p.estimator.b_max;
        rb.d_max = est.number("load_max_rad_per_s2");
        rb.voltage_gate_v = est.number("voltage_gate_v");
        rb.velocity_gate_rad_per_s = est.number("velocity_gate_rad_per_s");
        rb.outlier_threshold = est.number("outlier_threshold");
        rb.load_highpass_rad_per_s = est.number("load_highpass_rad_per_s");
        rb.load_filter_bandwidth_rad_per_s = est.number("load_filter_bandwidth_rad_per_s");
        rb.load_step_threshold = est.number("load_step_threshold");
        rb.restart_filters_on_change = est.boolean("restart_filters_on_change");
        rb.load_step_ratio = est.number("load_step_ratio");
        rb.glitch_threshold_rad = est.number("glitch_threshold_rad");
        rb.max_glitch_run_s = est.number("max_glitch_run_s");
        rb.settle_time_constants = est.number("settle_time_constants");
        rb.change_threshold = est.number("change_threshold");
        rb.change_memory_s = est.number("change_memory_s");
        rb.change_holdoff_s = est.number("change_holdoff_s");
        rb.restart_settle_level = est.number("restart_settle_level");
        if (p.estimator.method == EstimatorMethod::robust && !(rb.change_memory_s >= sc.sample_time_s))
          est.fail("change_memory_s", "must be ≥ sample_time_s = " + number_text(sc.sample_time_s));
        p.estimator.load_in_self_tuning =
            spec.type == ControllerType::smc_adaptive ? est.boolean("load_in_self_tuning") : false;
        p.estimator.load_feedforward = est.boolean("load_feedforward");
        if (p.estimator.method == EstimatorMethod::robust &&
            !(rb.load_filter_bandwidth_rad_per_s * sc.sample_time_s <= 1.0))
          est.fail("load_filter_bandwidth_rad_per_s",
                   "λ_d·Ts = " + number_text(rb.load_filter_bandwidth_rad_per_s * sc.sample_time_s) +
                       " is too large (allowed: λ_d ≤ 1/sample_time_s = " + number_text(1.0 / sc.sample_time_s) + ")");
        if (p.estimator.method == EstimatorMethod::robust &&
            !(rb.filter_bandwidth_rad_per_s * sc.sample_time_s <= 1.0))
          est.fail("filter_bandwidth_rad_per_s", "λ_f·Ts = " + number_text(rb.filter_bandwidth_rad_per_s * sc.sample_time_s) +
                                                     " is too large (allowed: λ_f ≤ 1/sample_time_s = " +
                                                     number_text(1.0 / sc.sample_time_s) + ")");
        break;
      }
    }
    sc.controllers.push_back(std::move(spec));
  }
  return sc;
}

}  // namespace

LqrParameters<double> nominal_lqr(const std::array<double, 2>& q, double r_weight, const std::string& source) {
  const double jn = qube_servo_2_inertia_kgm2(Attachment::none);
  const double an = QubeServo2::torque_constant_nm_per_a * QubeServo2::backemf_constant_v_s_per_rad /
                    (jn * QubeServo2::resistance_ohm);
  const double bn = QubeServo2::torque_constant_nm_per_a / (jn * QubeServo2::resistance_ohm);
  const auto sol = paper_error_model_lqr(an, bn, q[0], q[1], r_weight);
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

Scenario load_scenario_string(std::string_view text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name, int(e.source().begin.line), int(e.source().begin.column), "",
                      "TOML syntax error: " + std::string(e.description()));
  }
  Scenario sc = parse(root, source_name);
  sc.toml_text = std::string(text);
  validate(sc);
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  check_scenario_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(display_path(path), 0, 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return load_scenario_string(text.str(), display_path(path));
}

void validate(const Scenario& s) {
  check_scenario_limits(s);  // scenario_limits.hpp: sizes, derived quantities, schedule, stability
  if (!(s.sample_time_s > 0) || !(s.duration_s >= s.sample_time_s))
    throw ConfigError(s.source, 0, 0, "duration_s", "must be at least one sample_time_s");
  if (!s.motor.is_valid()) throw ConfigError(s.source, 0, 0, "plant", "invalid motor parameters");
  const bool exact = s.integrator == Integrator::exact_zoh && DcMotor<double>::is_linear(s.motor);
  if (!exact && !DcMotor<double>::is_step_stable(s.motor, s.sample_time_s, s.substeps))
    throw ConfigError(s.source, 0, 0, "substeps",
                      "RK4 would be unstable (allowed: substeps ≥ " +
                          std::to_string(DcMotor<double>::min_stable_substeps(s.motor, s.sample_time_s)) + ")");
  if (s.controllers.empty()) throw ConfigError(s.source, 0, 0, "controller", "no controller");
}

}  // namespace dcservo::io
