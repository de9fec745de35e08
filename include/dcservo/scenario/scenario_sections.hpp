// dcservo/scenario/scenario_sections.hpp — the sections of a scenario file
// (docs/model.md §10) as compositions of the parameter structs' own field
// lists (parameter_fields.hpp). A section lists which structs its keys go to
// and where they apply; the keys themselves, their ranges and defaults stay
// with the structs. The loader (src/scenario/scenario_loader.cpp), the key schema
// (scenario_schema.hpp, `dcservo keys`) and the tests walk these lists.
//
// A field whose member is itself described adds that struct's keys to the same
// table when its key is empty, or opens the sub-table of that name
// ([controller.estimator]). `applies` words are the choices of the section's
// enum keys (its selectors), bare or as `key=word` (selector_words,
// scenario_schema.hpp): a key applies when, for every selector its words name,
// the selector's value is among them. The loader and provenance use that one rule.
#pragma once

#include <algorithm>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::io {

constexpr auto fields(FieldsOf<PlantInertia>) noexcept {
  using P = PlantInertia;
  namespace r = ranges;
  return std::tuple{
      field("rotor_inertia_kgm2", &P::rotor_inertia_kgm2, "kg·m²", r::positive, "Rotor inertia J_m."),
      field("hub_mass_kg", &P::hub_mass_kg, "kg", r::nonnegative, "Hub mass (J_h = ½ m r²)."),
      field("hub_radius_m", &P::hub_radius_m, "m", r::nonnegative, "Hub radius."),
      field("disk_mass_kg", &P::disk_mass_kg, "kg", r::nonnegative, "Disk mass (J_d = ½ m r²)."),
      field("disk_radius_m", &P::disk_radius_m, "m", r::nonnegative, "Disk radius."),
      field("added_inertia_kgm2", &P::added_inertia_kgm2, "kg·m²", r::nonnegative,
            "Extra inertia turning with the rotor."),
  };
}
static_assert(lists_every_member<PlantInertia>());

constexpr auto fields(FieldsOf<SensorSpec>) noexcept {
  using P = SensorSpec;
  return std::tuple{
      field("model", &P::model, "", ranges::real, "Sensor model (docs/model.md §2)."),
      field("mount", &P::mount, "", ranges::real,
            "Where the encoder turns: on the output shaft, or on the motor shaft (gear_ratio × counts_per_rev counts "
            "per output turn).", "encoder"),
      field("", &P::encoder, "", ranges::real, "The encoder.", "encoder"),
      field("jitter_s", &P::jitter_s, "s", ranges::nonnegative,
            "Sample-time jitter: each sampling instant is off by δ_k uniform in [−jitter_s, jitter_s] "
            "(< sample_time_s/2); the controller assumes Ts. Every jittered sample is flagged."),
      field("jitter_seed", &P::jitter_seed, "1", ranges::closed(0, 9.007199254740992e15),
            "Seed of the jitter generator."),
      internal(&P::counts_per_output_rev, "Counts per output turn, from mount and gear_ratio."),
      internal(&P::faults, "[[sensor.fault]], read by the loader."),
  };
}

constexpr auto fields(FieldsOf<FaultSpec>) noexcept {
  using P = FaultSpec;
  namespace r = ranges;
  return std::tuple{
      field("at_s", &P::at_s, "s", r::nonnegative, "Time of the first faulty sample (first sample at or after it)."),
      field("duration_s", &P::duration_s, "s", r::nonnegative, "How long the fault lasts; 0 means one sample."),
      field("kind", &P::kind, "", r::real,
            "nan/inf/-inf: the signal reads that value; stuck: the measurement repeats the last good one; "
            "glitch: the angle jumps by glitch_counts."),
      field("signal", &P::signal, "", r::real, "Which signal a nan/inf/-inf fault corrupts.", "nan|inf|-inf"),
      field("glitch_counts", &P::glitch_counts, "counts", r::real,
            "Encoder count jump of a glitch (× 2π/counts_per_rev rad).", "glitch"),
  };
}
static_assert(lists_every_member<FaultSpec>());

constexpr auto fields(FieldsOf<ReferenceSpec>) noexcept {
  using P = ReferenceSpec;
  return std::tuple{
      field("", &P::component, "", ranges::real, "The first component."),
      field("offset_rad", &P::offset_rad, "rad", ranges::real, "Constant added to the reference."),
      field("", &P::limits, "", ranges::real, "Limits of the moves between waypoints ([[reference.waypoint]])."),
      field("path", &P::path, "", ranges::real,
            "CSV of the recorded reference (columns t_s, angle_rad, optional velocity_rad_per_s), relative to "
            "the scenario file; required.",
            "table"),
      field("settling_band_fraction", &P::settling_band_fraction, "1", Range{0.0, 1.0, true, true},
            "Half-width of the settling band of the per-move figures (summary.json \"moves\"), as a fraction "
            "of each move's distance.",
            "step|move"),
  };
}
static_assert(lists_every_member<ReferenceSpec>());

constexpr auto fields(FieldsOf<ControllerKeys>) noexcept {
  using P = ControllerKeys;
  return std::tuple{
      field("type", &P::type, "", ranges::real, "Controller kind."),
      field("name", &P::name, "", ranges::real,
            "Label in tables, summary.json and the CSV file name; default: the type (type-2, … when taken)."),
      field("", &P::pid, "", ranges::real, "PID gains.", "pid"),
      field("", &P::lqr_weights, "", ranges::real, "LQR weights.", "lqr"),
      field("", &P::smc, "", ranges::real, "Sliding mode control.", "smc-fixed|smc-adaptive"),
  };
}
static_assert(lists_every_member<ControllerKeys>());

/// The top level and [plant]: keys over Scenario itself.
struct TopSection {};
struct PlantSection {};

constexpr auto section_fields(TopSection) noexcept {
  using P = Scenario;
  namespace r = ranges;
  return std::tuple{
      field("name", &P::name, "", r::real, "Scenario name, shown in tables and summary.json; default: the file name."),
      field("duration_s", &P::duration_s, "s", Range{0.0, 1e6, true, false}, "Simulated time."),
      field("sample_time_s", &P::sample_time_s, "s", Range{0.0, 1.0, true, false}, "Controller period Ts."),
      field("substeps", &P::substeps, "1", r::closed(1, 100000),
            "RK4 steps per controller period; r·Ts/substeps must be ≤ 2.5, r = max(R/L, (b + τ_c/ω_ε)/J) "
            "(τ_c/ω_ε with friction_model = \"smooth\" only). \"auto\": the smallest such count."),
      field("integrator", &P::integrator_choice, "", r::real,
            "Plant integration: the exact zero-order-hold solution (piecewise-linear plant: no friction, or "
            "stick-slip friction split exactly at its mode changes; falls back to RK4 while smooth "
            "coulomb_friction_nm > 0), RK4 with substeps, or auto: exact ZOH unless smooth friction with "
            "coulomb_friction_nm > 0 throughout or jitter_s > 0, then RK4. summary.json names the one that ran."),
  };
}

constexpr auto section_fields(PlantSection) noexcept {
  using P = Scenario;
  return std::tuple{
      field("preset", &P::preset, "", ranges::real, "Motor preset (docs/model.md §1)."),
      field("attachment", &P::attachment, "", ranges::real, "Attachment on the hub."),
      field("", &P::inertia, "", ranges::real, "Inertia geometry."),
      field("", &P::motor_side, "", ranges::real, "Motor parameters."),
      field("", &P::drivetrain, "", ranges::real, "Gearbox (docs/model.md §1, Gearbox)."),
      field("datasheet", &P::datasheet, "", ranges::real, "A motor from its datasheet (docs/model.md §1)."),
      internal(&P::has_datasheet, "Whether [plant.datasheet] is written."),
  };
}

/// [driver]: keys over Scenario::driver.
struct DriverSection {};
constexpr auto section_fields(DriverSection) noexcept {
  using P = Scenario;
  return std::tuple{field("", &P::driver, "", ranges::real, "The motor driver (docs/model.md §4, Driver)."),
                    internal(&P::has_driver, "Whether [driver] is written.")};
}

/// [[plant.schedule]]: at_s, and any of the kScheduleKeys of [plant] (default: unchanged).
struct ScheduleTime {
  double at_s = 0.0;
};
constexpr auto fields(FieldsOf<ScheduleTime>) noexcept {
  return std::tuple{field("at_s", &ScheduleTime::at_s, "s", ranges::nonnegative,
                          "Time from which the change applies (first sample at or after it).")};
}
inline constexpr std::string_view kScheduleKeyArray[] = {
    "attachment", "added_inertia_kgm2", "load_torque_nm", "voltage_limit_v", "viscous_friction_nm_s_per_rad",
    "coulomb_friction_nm"};
inline constexpr std::span<const std::string_view> kScheduleKeys{kScheduleKeyArray};

// ---------------------------------------------------------------- walking the lists

/// One key as the walk sees it; `applies` joins the words of the enclosing fields.
struct KeyView {
  std::string_view key;
  std::string_view unit;
  std::string_view meaning;
  Range range;
  std::string_view applies;  // valid during the walk's call only
  int first = 0;
  int count = 0;  // −1: an internal member (no key)
};

/// The words of a nested field's `applies` joined with its enclosing field's.
/// Words of another selector add a condition (an SMC's estimator key that
/// needs method "robust": "smc-fixed|smc-adaptive|method=robust"); words the outer
/// list already has narrow it (the SMC's `rho`, "smc-fixed" inside
/// "smc-fixed|smc-adaptive", applies to smc-fixed only).
inline std::string join_applies(const std::string& outer, std::string_view inner) {
  if (outer.empty()) return std::string(inner);
  if (inner.empty()) return outer;
  bool narrows = false;
  for_each_word(inner, [&](std::string_view w) { narrows = narrows || in_bar_list(outer, w); });
  if (!narrows) return outer + "|" + std::string(inner);
  std::string out;
  const auto add = [&out](std::string_view w) { (out += out.empty() ? "" : "|") += w; };
  for_each_word(outer, [&](std::string_view w) { if (in_bar_list(inner, w)) add(w); });
  for_each_word(inner, [&](std::string_view w) { if (!in_bar_list(outer, w)) add(w); });
  return out;
}

/// Calls on_key(view, member) for every key and internal member of the table
/// `fields` describes over obj (flattening unnamed nested structs), and
/// on_table(name, member, applies) for every named nested struct (a sub-table).
template <typename Obj, typename Tuple, typename OnKey, typename OnTable>
void walk_fields(Obj& obj, const Tuple& list, const std::string& applies, OnKey&& on_key, OnTable&& on_table) {
  std::apply(
      [&](const auto&... f) {
        auto one = [&](const auto& fd) {
          using M = typename std::decay_t<decltype(fd)>::Member;
          auto& member = obj.*fd.member;
          std::string joined;  // allocated only where the field narrows or adds a condition
          const std::string& a = fd.applies.empty() ? applies : (joined = join_applies(applies, fd.applies));
          if constexpr (Described<M>) {
            if (fd.key.empty())
              walk_fields(member, fields_of<M>(), a, on_key, on_table);
            else
              on_table(fd.key, member, a);
          } else {
            on_key(KeyView{fd.key, fd.unit, fd.meaning, fd.range, a, fd.first, fd.count}, member);
          }
        };
        (one(f), ...);
      },
      list);
}

template <typename Obj, typename OnKey, typename OnTable>
void walk_fields(Obj& obj, const std::string& applies, OnKey&& on_key, OnTable&& on_table) {
  walk_fields(obj, fields_of<std::remove_const_t<Obj>>(), applies, on_key, on_table);
}

/// "a|b|c", the texts of E's table.
template <typename E>
std::string choices_of() {
  std::string out;
  for (const auto& e : enum_table(EnumTag<E>{})) out += (out.empty() ? "" : "|") + std::string(e.text);
  return out;
}

/// The schema row of one key (member value = its default in the schema, or the current value).
template <typename M>
KeySpec key_spec(std::string_view section, const KeyView& v, const M& value) {
  KeySpec s{section, v.key, ValueKind::number};
  s.min = v.range.lo;
  s.max = v.range.hi;
  s.min_open = v.range.lo_open;
  s.max_open = v.range.hi_open;
  s.doc = v.meaning;
  s.unit = v.unit;
  if constexpr (IsStdArray<M>::value) {
    const int n = v.count > 0 ? v.count : int(value.size());
    s.kind = n == 1 ? ValueKind::number : ValueKind::number_pair;
    s.default_number = double(value[std::size_t(v.first)]);
    if (n == 2) s.default_second = double(value[std::size_t(v.first + 1)]);
  } else if constexpr (std::is_same_v<M, bool>) {
    s.kind = ValueKind::boolean;
    s.default_number = value ? 1.0 : 0.0;
  } else if constexpr (std::is_enum_v<M>) {
    s.kind = ValueKind::string;
    static const std::string choices = choices_of<M>();
    s.choices = choices;
    s.default_text = enum_text(value);
  } else if constexpr (std::is_integral_v<M>) {
    s.kind = ValueKind::integer;
    s.default_number = double(value);
  } else if constexpr (std::is_floating_point_v<M>) {
    s.default_number = double(value);
  } else {
    s.kind = ValueKind::string;  // free text (names)
    s.default_text = "(see meaning)";
  }
  return s;
}

}  // namespace dcservo::io
