// Scenario loading: toml++ parse, then one reader per section, each reading
// its table through the field lists of the parameter structs (table_reader.hpp),
// then the rules between keys (check_relations: pure, it derives nothing), then
// the derived values (resolve_derived: each LQR's K from its weights and the
// nominal plant, docs/model.md §8, one Riccati solve per LQR per load). Every
// failure is a ConfigError naming file, line, key and the allowed values.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "dcservo/continuous_riccati.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_limits.hpp"
#include "dcservo/scenario/scenario_sections.hpp"
#include "scenario/scenario_toml.hpp"
#include "scenario/table_reader.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

double PlantInertia::total(Attachment attachment) const noexcept {
  const double hub = 0.5 * hub_mass_kg * std::pow(hub_radius_m, 2);
  const double disk = 0.5 * disk_mass_kg * std::pow(disk_radius_m, 2);
  return rotor_inertia_kgm2 + hub + (attachment == Attachment::disk ? disk : 0.0) + added_inertia_kgm2;
}

std::vector<SegmentTiming> Scenario::move_segments() const {
  std::vector<SegmentTiming> out;
  if (reference_type == ReferenceKind::move && prepared_reference) {
    out = prepared_reference->segments;
    for (SegmentTiming& s : out) {
      s.from_rad += reference.offset_rad();
      s.target_rad += reference.offset_rad();
    }
  } else if (reference_type == ReferenceKind::step) {
    std::vector<ReferenceComponent<double>> steps;
    for (int n = 0; n < reference.size(); ++n)
      if (reference.component(n).type == ReferenceKind::step) steps.push_back(reference.component(n));
    std::stable_sort(steps.begin(), steps.end(), [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
    double angle = reference.offset_rad();
    for (std::size_t n = 0; n < steps.size(); ++n) {
      const auto& c = steps[n];
      const double end = n + 1 < steps.size() ? steps[n + 1].start_s : HUGE_VAL;
      out.push_back({std::uint64_t(n + 1), c.start_s, c.start_s + c.rise_time_s, end, angle, angle + c.height_rad});
      angle += c.height_rad;
    }
  }
  for (SegmentTiming& s : out) s.end_s = std::min(s.end_s, duration_s);
  return out;
}

MotorParameters<double> output_plant(const Scenario& sc, Attachment attachment, double added_inertia_kgm2) {
  MotorParameters<double> m = sc.motor_side;
  m.inertia_kgm2 = sc.inertia.rotor_inertia_kgm2;
  if (sc.has_driver && sc.driver.supply_voltage_v < m.voltage_limit_v) m.voltage_limit_v = sc.driver.supply_voltage_v;
  Drivetrain<double> g = sc.drivetrain;
  // J_l: the hub, the attachment and the added inertia turn with the output shaft.
  const double hub = 0.5 * sc.inertia.hub_mass_kg * std::pow(sc.inertia.hub_radius_m, 2);
  const double disk = 0.5 * sc.inertia.disk_mass_kg * std::pow(sc.inertia.disk_radius_m, 2);
  g.output_inertia_kgm2 = hub + (attachment == Attachment::disk ? disk : 0.0) + added_inertia_kgm2 + g.output_inertia_kgm2;
  return reflect_to_output(m, g);
}

Compliance<double> Scenario::compliance() const noexcept {
  MotorParameters<double> m = motor_side;
  m.inertia_kgm2 = inertia.rotor_inertia_kgm2;
  return compliance_of(m, drivetrain);
}

int Scenario::counts_per_output_rev() const noexcept {
  const int cpr = sensor.encoder.counts_per_rev;
  if (sensor.mount == SensorMount::output) return cpr;
  const double n = std::round(drivetrain.gear_ratio * double(cpr));
  return n > 2e9 ? 2000000000 : int(n);
}

LoopSettings<double> Scenario::loop_settings() const noexcept {
  LoopSettings<double> s;
  s.duration_s = duration_s;
  s.sample_time_s = sample_time_s;
  s.substeps = substeps;
  s.integrator = integrator;
  s.motor = motor;
  s.nominal_resistance_ohm = nominal.resistance_ohm;
  s.nominal_backemf_v_s_per_rad = nominal.backemf_constant_v_s_per_rad;
  s.has_driver = has_driver;
  s.driver = driver;
  s.compliance = compliance();
  s.sensor_on_motor_side = sensor.mount == SensorMount::motor;
  s.jitter_s = sensor.jitter_s;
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

/// The preset's constants (docs/model.md §1, Presets): motor side, geometry, gear.
void apply_preset(Scenario& sc) {
  if (sc.preset == PlantPreset::qube_servo_2) return;  // the members' defaults
  const bool high = sc.preset == PlantPreset::srv02_high_gear;
  MotorParameters<double> m;
  m.resistance_ohm = Srv02::resistance_ohm;
  m.inductance_h = Srv02::inductance_h;
  m.torque_constant_nm_per_a = Srv02::torque_constant_nm_per_a;
  m.backemf_constant_v_s_per_rad = Srv02::backemf_constant_v_s_per_rad;
  m.voltage_limit_v = Srv02::voltage_limit_v;
  sc.motor_side = m;
  sc.inertia = PlantInertia{Srv02::rotor_side_inertia_kgm2, 0.0, 0.0, Srv02::disc_mass_kg, Srv02::disc_radius_m, 0.0};
  Drivetrain<double> g;
  g.gear_ratio = high ? Srv02::high_gear_ratio : Srv02::low_gear_ratio;
  g.gear_efficiency = Srv02::gear_efficiency;
  g.motor_efficiency = Srv02::motor_efficiency;
  g.output_inertia_kgm2 = Srv02::output_inertia_kgm2(
      g.gear_ratio, high ? Srv02::high_gear_equivalent_inertia_kgm2 : Srv02::low_gear_equivalent_inertia_kgm2);
  g.output_viscous_friction_nm_s_per_rad =
      high ? Srv02::high_gear_viscous_nm_s_per_rad : Srv02::low_gear_viscous_nm_s_per_rad;
  sc.drivetrain = g;
}

/// Two bodies (drivetrain.hpp): a finite gear stiffness (the two-mass drive) or backlash. Each is
/// simulated by its exact linear modes, so it takes no friction mode, no current limit and no RK4,
/// not both at once, and it needs inertia on both sides.
void check_compliance(const TableReader& plant, const Scenario& sc) {
  const Compliance<double> c = sc.compliance();
  if (!c.active() && sc.drivetrain.gear_damping_nm_s_per_rad != 0.0)
    plant.fail("gear_damping_nm_s_per_rad", "a damping without a finite gear_stiffness_nm_per_rad does nothing "
                                            "(allowed: 0, or set the stiffness)");
  if (!c.active() && !c.has_play()) return;
  if (c.active() && c.backlash_rad > 0.0)
    plant.fail("backlash_rad", "not yet supported: backlash together with a finite gear_stiffness_nm_per_rad "
                               "(allowed: one of them)");
  const std::string what = c.active() ? "not yet supported with a compliant drive (gear_stiffness_nm_per_rad finite): "
                                      : "not yet supported with backlash (backlash_rad > 0): ";
  const char* own_key = c.active() ? "gear_stiffness_nm_per_rad" : "backlash_rad";
  for (auto [key, value] : {std::pair{"coulomb_friction_nm", sc.motor_side.coulomb_friction_nm},
                            std::pair{"static_friction_nm", sc.motor_side.static_friction_nm},
                            std::pair{"output_coulomb_friction_nm", sc.drivetrain.output_coulomb_friction_nm}})
    if (value != 0.0) plant.fail(key, what + "Coulomb and static friction (allowed: 0)");
  if (sc.has_driver && std::isfinite(sc.driver.current_limit_a))
    plant.fail(own_key, what + "a driver current limit (allowed: [driver] current_limit_a = inf)");
  if (sc.integrator_choice == IntegratorChoice::rk4 || sc.sensor.jitter_s > 0.0)
    plant.fail(own_key, what + "integrator = \"rk4\" or sample-time jitter (it integrates by its exact ZOH)");
  if (!(c.motor_side_inertia_kgm2 > 0.0) || !(sc.motor.inertia_kgm2 - c.motor_side_inertia_kgm2 > 0.0))
    plant.fail(own_key, "a two-body drive needs inertia on both sides of the shaft: J_m' = " +
                                                number_text(c.motor_side_inertia_kgm2) + ", J_l = " +
                                                number_text(sc.motor.inertia_kgm2 - c.motor_side_inertia_kgm2) +
                                                " kg·m² (allowed: both > 0)");
}

/// The motor of a [plant]-like table: the preset, then the datasheet, then the keys written over them.
/// `subtables`: what else the table may hold ("schedule" in [plant]).
void read_motor_keys(TableReader& plant, Scenario& sc, const std::vector<std::string_view>& subtables) {
  {
    // First pass: every key checked, the preset and the datasheet known; then
    // the preset's constants, the sheet's, and the keys written over them.
    Scenario first = sc;
    plant.read(first, section_fields(PlantSection{}), subtables, {}, kNothing);
    sc.preset = first.preset;
    apply_preset(sc);
    if (const toml::table* ds = plant.subtable("datasheet")) {
      TableReader sheet(sc.source, *ds, plant.section() + ".datasheet");
      for (auto key : {"stall_torque_nm", "stall_current_a", "no_load_speed_rpm", "no_load_current_a", "rated_voltage_v"})
        if (!sheet.has(key)) sheet.fail_at(ds->source(), key, "missing (a datasheet motor needs it)");
      if (const std::string_view why = datasheet_problem(first.datasheet); !why.empty())
        sheet.fail("no_load_current_a", std::string(why.substr(why.find(':') + 2)));
      sc.has_datasheet = true;
      sc.datasheet = first.datasheet;
      sc.motor_side = motor_from_datasheet(sc.datasheet, sc.motor_side);
      if (sc.datasheet.rotor_inertia_kgm2 > 0.0) sc.inertia.rotor_inertia_kgm2 = sc.datasheet.rotor_inertia_kgm2;
    }
  }
  plant.read(sc, section_fields(PlantSection{}), subtables, {}, kNothing);
}

/// [design_plant]: the model the LQR is designed on and Eq. 40 prices with, written with the keys
/// of [plant] (docs/model.md §8); without it, the nominal plant derived from [plant].
void read_design_plant(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("design_plant");
  if (t == nullptr) return;
  TableReader design(sc.source, *t, "design_plant");
  Scenario d;
  d.source = sc.source;
  read_motor_keys(design, d, {});
  for (auto [key, value] : {std::pair{"backlash_rad", d.drivetrain.backlash_rad},
                            std::pair{"gear_stiffness_nm_per_rad", 1.0 / d.drivetrain.gear_stiffness_nm_per_rad}})
    if (value != 0.0) design.fail(key, "the design model is rigid and reflected (allowed: the default)");
  sc.nominal = output_plant(d, d.attachment, d.inertia.added_inertia_kgm2);
  sc.has_design_plant = true;
  if (const Violation v = check(sc.nominal); !v.ok())
    design.fail(v.key, "design_plant." + std::string(v.key) + ": " + violation_text(v));
}

void read_plant(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("plant");
  TableReader plant(sc.source, t ? *t : kEmpty, "plant");
  read_motor_keys(plant, sc, {"schedule"});
  if (sc.has_driver && std::isinf(sc.driver.supply_voltage_v)) sc.driver.supply_voltage_v = sc.motor_side.voltage_limit_v;
  sc.motor = output_plant(sc, sc.attachment, sc.inertia.added_inertia_kgm2);
  sc.nominal = output_plant(sc, Attachment::none, 0.0);
  check_compliance(plant, sc);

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
    current.motor = output_plant(current, current.attachment, current.inertia.added_inertia_kgm2);
    sc.schedule.push_back({p.at, current.motor});
  }
}

void read_driver(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("driver");
  if (t == nullptr) return;
  TableReader driver(sc.source, *t, "driver");
  driver.read(sc, section_fields(DriverSection{}), {}, {}, kNothing);
  sc.has_driver = true;
}

/// The driver's delay ends inside every period, the shortest jittered one included (driver.hpp).
void check_driver_delay(const TableReader& top, const Scenario& sc) {
  const toml::table* t = top.subtable("driver");
  if (t == nullptr) return;
  const double shortest = sc.sample_time_s - 2.0 * sc.sensor.jitter_s;
  if (sc.driver.delay_s < shortest) return;
  TableReader(sc.source, *t, "driver")
      .fail("delay_s", "value " + number_text(sc.driver.delay_s) + " out of range (allowed: number in [0, " +
                           number_text(shortest) + "), below sample_time_s" +
                           (sc.sensor.jitter_s > 0.0 ? " − 2·jitter_s, the shortest period)" : ")"));
}

void read_sensor(const TableReader& top, Scenario& sc, Places& places) {
  const toml::table* t = top.subtable("sensor");
  TableReader sensor(sc.source, t ? *t : kEmpty, "sensor");
  sensor.read(sc.sensor, fields_of<SensorSpec>(), {"fault"}, {}, kNothing);
  sc.sensor.counts_per_output_rev = sc.counts_per_output_rev();
  if (!(sc.sensor.jitter_s < 0.5 * sc.sample_time_s))
    sensor.fail("jitter_s", "value " + number_text(sc.sensor.jitter_s) +
                                " out of range (allowed: number in [0, " + number_text(0.5 * sc.sample_time_s) +
                                "), below sample_time_s/2)");
  const double count_rad = 6.283185307179586 / double(sc.counts_per_output_rev());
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

/// FNV-1a 64 of bytes, as "fnv1a64:<16 hex digits>" (the digest of a reference table).
std::string fnv1a64_text(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return "fnv1a64:" + std::string(buf);
}

inline constexpr std::size_t kMaxWaypoints = 100000;


/// The rows of a reference CSV (t_s, angle_rad, optional velocity_rad_per_s),
/// checked like a log: header names, finite numbers, strictly increasing time;
/// a problem throws ConfigError naming the file and row (1 = the header).
void parse_reference_csv(const std::string& text, const std::string& shown, PreparedReference& out) {
  std::istringstream in(text);
  std::string line;
  const auto fail = [&](std::size_t row, const std::string& column, const std::string& problem) {
    throw ConfigError(shown, int(row), 0, column.empty() ? "" : column, "row " + std::to_string(row) + ": " + problem);
  };
  if (!std::getline(in, line)) fail(1, "", "empty file (expected a header row t_s,angle_rad[,velocity_rad_per_s])");
  const std::vector<std::string> header = split_csv_line(line);
  const auto find = [&](std::string_view name) {
    for (std::size_t n = 0; n < header.size(); ++n)
      if (header[n] == name) return int(n);
    return -1;
  };
  const int ct = find("t_s"), ca = find("angle_rad"), cv = find("velocity_rad_per_s");
  if (ct < 0 || ca < 0) fail(1, ct < 0 ? "t_s" : "angle_rad", "missing column (the header must name t_s and angle_rad)");
  out.table_has_velocity = cv >= 0;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const auto number = [&](int column) {
      const std::string& name = header[std::size_t(column)];
      if (std::size_t(column) >= cells.size() || cells[std::size_t(column)].empty()) fail(row, name, "empty cell");
      const std::string& cell = cells[std::size_t(column)];
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(cell.c_str(), &end);
      if (end != cell.c_str() + cell.size() || errno == ERANGE) fail(row, name, "not a number: '" + safe_text(cell) + "'");
      if (!std::isfinite(x)) fail(row, name, "not finite: '" + safe_text(cell) + "'");
      return x;
    };
    TablePoint p{number(ct), number(ca), cv >= 0 ? number(cv) : 0.0};
    if (!(p.t_s >= 0.0)) fail(row, "t_s", "negative time " + number_text(p.t_s) + " (allowed: t_s ≥ 0)");
    if (!out.table.empty() && !(p.t_s > out.table.back().t_s))
      fail(row, "t_s", "time " + number_text(p.t_s) + " not after the previous row's " + number_text(out.table.back().t_s) +
                           " (t_s must increase strictly)");
    out.table.push_back(p);
  }
  if (out.table.size() < 2) fail(row, "", "fewer than two rows of data (allowed: two or more)");
  if (!out.table_has_velocity) estimate_table_velocities(out.table);
}

void read_reference(const TableReader& top, Scenario& sc) {
  const toml::table* t = top.subtable("reference");
  TableReader ref(sc.source, t ? *t : kEmpty, "reference");
  ReferenceSpec spec;
  ref.read(spec, fields_of<ReferenceSpec>(), {"add", "waypoint"}, {}, kNothing);
  sc.reference_type = spec.component.type;
  sc.settling_band_fraction = spec.settling_band_fraction;
  sc.reference = Reference<double>(spec.component, spec.offset_rad);
  for (const toml::table* e : ref.table_array("add")) {
    TableReader add(sc.source, *e, "reference.add");
    ReferenceComponent<double> c;
    add.read(c, fields_of<ReferenceComponent<double>>(), {}, {"type"}, kNothing);
    if (c.type == ReferenceKind::move || c.type == ReferenceKind::table)
      add.fail("type", "'" + std::string(enum_text(c.type)) +
                           "' is a [reference] type only (allowed here: ramp, sine, step)");
    if (!sc.reference.add(c))
      add.fail_at(e->source(), "type", "too many components (allowed: at most " +
                                           std::to_string(Reference<double>::kMaxComponents) + " in all)");
  }
  const auto waypoints = ref.table_array("waypoint");
  if (spec.component.type != ReferenceKind::move && !waypoints.empty())
    ref.fail("waypoint", "[[reference.waypoint]] does not apply to reference type '" +
                             std::string(enum_text(spec.component.type)) + "' (applies to: move)");
  if (spec.component.type == ReferenceKind::move) {
    if (!(spec.limits.max_velocity_rad_per_s > 0.0))
      ref.fail("max_velocity_rad_per_s", "required > 0 for type = \"move\" (allowed: number in (0, inf))");
    if (!(spec.limits.max_acceleration_rad_per_s2 > 0.0))
      ref.fail("max_acceleration_rad_per_s2", "required > 0 for type = \"move\" (allowed: number in (0, inf))");
    if (waypoints.empty()) ref.fail("waypoint", "type = \"move\" needs one or more [[reference.waypoint]] tables");
    if (waypoints.size() > kMaxWaypoints)
      ref.fail("waypoint", std::to_string(waypoints.size()) + " waypoints (allowed: at most " +
                               std::to_string(kMaxWaypoints) + ")");
    auto prepared = std::make_shared<PreparedReference>();
    for (const toml::table* e : waypoints) {
      TableReader w(sc.source, *e, "reference.waypoint", ref.selectors());
      Waypoint wp;
      w.read(wp, fields_of<Waypoint>(), {}, {"angle_rad"}, kNothing);
      prepared->waypoints.push_back(wp);
    }
    prepared->phases.resize(kPhasesPerWaypoint * prepared->waypoints.size());
    prepared->segments.resize(prepared->waypoints.size());
    const std::size_t n = build_profile(0.0, prepared->waypoints, spec.limits, prepared->phases, prepared->segments);
    prepared->phases.resize(n);
    sc.reference.set_profile(prepared->phases);
    sc.prepared_reference = std::move(prepared);
  }
  if (spec.component.type == ReferenceKind::table) {
    if (!ref.has("path")) ref.fail("path", "required for type = \"table\" (a CSV file, relative to the scenario file)");
    const toml::node* node = ref.table().get("path");
    const toml::source_region& where = node->source();
    const fs::path scenario_file = where.path && !where.path->empty() ? fs::path(*where.path) : fs::path(sc.source);
    fs::path csv(spec.path);
    if (csv.is_relative()) csv = scenario_file.parent_path() / csv;
    auto prepared = std::make_shared<PreparedReference>();
    prepared->table_path = spec.path;
    const std::string text = read_input_file(csv, kReferenceTableInput);
    prepared->table_digest = fnv1a64_text(text);
    parse_reference_csv(text, display_path(csv), *prepared);
    sc.reference.set_table(prepared->table);
    sc.prepared_reference = std::move(prepared);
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
/// friction, or stick-slip friction; a driver current limit adds modes, dc_motor.hpp) and there is no jitter.
void resolve_integrator(Scenario& sc) {
  switch (sc.integrator_choice) {
    case IntegratorChoice::rk4: sc.integrator = Integrator::rk4; return;
    case IntegratorChoice::exact_zoh: sc.integrator = Integrator::exact_zoh; return;
    case IntegratorChoice::automatic: break;
  }
  bool linear_somewhere = DcMotor<double>::is_piecewise_linear(sc.motor);
  for (const auto& ev : sc.schedule)
    linear_somewhere = linear_somewhere || DcMotor<double>::is_piecewise_linear(ev.parameters);
  sc.integrator = sc.sensor.jitter_s > 0.0 || !linear_somewhere ? Integrator::rk4 : Integrator::exact_zoh;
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
/// change), each controller's parameters (check()) and the robust filters'
/// λ·Ts ≤ 1. Pure: it reads the scenario and derives nothing (the LQR's K is
/// resolve_derived's).
void check_relations(const Scenario& sc, const Places& at, const Fail& fail) {
  if (sc.duration_s < sc.sample_time_s)
    fail(at.top, "duration_s", "shorter than one sample (sample_time_s = " + number_text(sc.sample_time_s) + ")");
  if (const Violation v = check(sc.motor); !v.ok()) fail(at.top, "plant", "plant." + std::string(v.key) + ": " + violation_text(v));
  check_stability(sc, sc.motor, "", at.top, fail);
  for (const auto& change : sc.schedule)
    check_stability(sc, change.parameters, " after the change at " + number_text(change.at_s) + " s", at.top, fail);
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    const ControllerSpec& spec = sc.controllers[n];
    const TableReader* c = n < at.controllers.size() ? &at.controllers[n] : nullptr;
    const TableReader* e = n < at.estimators.size() ? &at.estimators[n] : nullptr;
    if (spec.lqr()) continue;  // its weights are in range (read); K is resolved, not checked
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

// ---------------------------------------------------------------- derived values

/// What the keys determine, computed once per load after check_relations: each
/// LQR's K from its weights Q, R and the nominal plant sc.nominal (docs/model.md
/// §8, one continuous Riccati solve each). A weight pair without a stabilising
/// solution fails at the controller's q (or r_weight).
void resolve_derived(Scenario& sc, const Places& at, const Fail& fail) {
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    LqrSpec* lqr = sc.controllers[n].lqr();
    if (lqr == nullptr) continue;
    const TableReader* c = n < at.controllers.size() ? &at.controllers[n] : nullptr;
    try {
      lqr->gains = nominal_lqr(lqr->weights, sc.nominal, sc.source);
    } catch (const ConfigError& err) {
      fail(c, c && c->has("q") ? "q" : "r_weight", err.problem());
    }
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

Scenario parse(const toml::table& given_root, const std::string& file, const MotorParameters<double>* design_nominal,
               const std::vector<ControllerSpec>* loaded_controllers) {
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
  top.read(sc, section_fields(TopSection{}), {"plant", "design_plant", "driver", "sensor", "reference", "controller", "extends"}, {},
           kNothing);
  if (!top.has("name")) sc.name = file;
  Places places;
  places.top = &top;
  read_driver(top, sc);
  read_plant(top, sc);
  read_design_plant(top, sc);
  read_sensor(top, sc, places);
  check_driver_delay(top, sc);
  resolve_integrator(sc);
  if (auto_substeps) resolve_auto_substeps(sc);
  read_reference(top, sc);
  if (loaded_controllers != nullptr) sc.controllers = *loaded_controllers;
  else read_controllers(top, root, sc, places);  // [controller.estimator] too, read once with its controller
  const Fail at_key = [](const TableReader* r, std::string_view key, const std::string& problem) {
    if (r == nullptr) throw ConfigError("", 0, 0, std::string(key), problem);
    r->fail(key, problem);
  };
  check_relations(sc, places, at_key);
  if (design_nominal != nullptr) sc.nominal = *design_nominal;  // before the one Riccati solve per LQR
  if (loaded_controllers == nullptr) resolve_derived(sc, places, at_key);  // loaded ones carry their K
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

namespace {
std::atomic<std::uint64_t> g_riccati_solves{0};
}  // namespace

std::uint64_t riccati_solves() noexcept { return g_riccati_solves.load(std::memory_order_relaxed); }

LqrParameters<double> nominal_lqr(const LqrWeights<double>& w, const MotorParameters<double>& nominal,
                                  const std::string& source) {
  g_riccati_solves.fetch_add(1, std::memory_order_relaxed);
  // A_n = (k_t k_m/R + b)/J written as (k_t k_m + b R)/(J R): for b = 0 the paper's k_t k_m/(J R) bit for bit.
  const double jn = nominal.inertia_kgm2, r = nominal.resistance_ohm;
  const double an = (nominal.torque_constant_nm_per_a * nominal.backemf_constant_v_s_per_rad +
                     nominal.viscous_friction_nm_s_per_rad * r) / (jn * r);
  const double bn = nominal.torque_constant_nm_per_a / (jn * r);
  const auto sol = paper_error_model_lqr(an, bn, w.q[0], w.q[1], w.r_weight);
  if (!sol.ok) throw ConfigError(source, 0, 0, "controller.q", "the Riccati equation has no stabilising solution");
  LqrParameters<double> p;
  p.gain = {sol.k(0, 0), sol.k(0, 1)};
  p.nominal_a_per_s = an;
  p.nominal_b = bn;
  return p;
}

LqrParameters<double> nominal_lqr(const LqrWeights<double>& w, const std::string& source) {
  return nominal_lqr(w, preset_nominal_plant(PlantPreset::qube_servo_2), source);
}

MotorParameters<double> preset_nominal_plant(PlantPreset preset) {
  Scenario sc;
  sc.preset = preset;
  apply_preset(sc);
  return output_plant(sc, Attachment::none, 0.0);
}

Scenario load_scenario_table(const toml::table& root, const std::string& source_name,
                             const MotorParameters<double>* design_nominal,
                             const std::vector<ControllerSpec>* loaded_controllers) {
  return parse(root, source_name, design_nominal, loaded_controllers);
}

namespace {
Scenario load_text(std::string_view text, const std::string& source_name, const fs::path& location, ExtendsPolicy extends) {
  const ScenarioDocument doc = parse_scenario_toml(text, source_name, location, extends);
  Scenario sc = parse(doc.root, source_name, nullptr, nullptr);
  sc.toml_text = scenario_text(doc, text);
  validate(sc);
  return sc;
}
}  // namespace

Scenario load_scenario_string(std::string_view text, const std::string& source_name, ExtendsPolicy extends) {
  return load_text(text, source_name, fs::path(source_name), extends);
}

std::string read_scenario_file(const fs::path& path) { return read_input_file(path, kScenarioInput); }

Scenario load_scenario_file(const std::string& path) {
  return load_text(read_scenario_file(path), display_path(path), fs::path(path), ExtendsPolicy::resolve);
}

void validate(const Scenario& s) {
  check_scenario_limits(s);  // scenario_limits.hpp: sizes, derived quantities, schedule, stability
  if (!(s.sample_time_s > 0)) throw ConfigError(s.source, 0, 0, "sample_time_s", "must be > 0");
  if (s.controllers.empty()) throw ConfigError(s.source, 0, 0, "controller", "no controller");
  check_relations(s, Places{}, [&](const TableReader*, std::string_view key, const std::string& problem) {
    throw ConfigError(s.source, 0, 0, std::string(key), problem);
  });
}

void resolve(Scenario& s) {
  resolve_derived(s, Places{}, [&](const TableReader*, std::string_view key, const std::string& problem) {
    throw ConfigError(s.source, 0, 0, "controller." + std::string(key), problem);
  });
}

}  // namespace dcservo::io
