// The scenario key table, derived from the field lists of the parameter
// structs (scenario_sections.hpp); nothing here names a key.
#include "dcservo/scenario/scenario_schema.hpp"

#include <cmath>
#include <deque>
#include <sstream>
#include <vector>

#include "dcservo/scenario/scenario_sections.hpp"

namespace dcservo::io {
namespace {

std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}


struct Builder {
  std::vector<KeySpec> rows;

  template <typename M>
  void add(std::string_view section, const KeyView& v, const M& value, bool required, bool unchanged) {
    if (v.count < 0) return;  // internal member
    KeySpec s = key_spec(section, v, value);
    s.applies_to = keep_text(std::string(v.applies));
    s.required = required;
    if (unchanged) s.default_text = "(unchanged)";
    rows.push_back(s);
  }

  template <typename Obj, typename Tuple>
  void table(std::string_view section, const Obj& obj, const Tuple& list, std::initializer_list<std::string_view> required,
             const std::string& applies = {}) {
    std::vector<std::pair<std::string, std::string>> subtables;
    walk_fields(
        obj, list, applies,
        [&](const KeyView& v, const auto& m) {
          bool req = false;
          for (auto r : required) req = req || r == v.key;
          add(section, v, m, req, false);
        },
        [&](std::string_view name, const auto& sub, const std::string& a) {
          table(keep_text(std::string(section) + "." + std::string(name)), sub, fields_of<std::decay_t<decltype(sub)>>(), {},
                a);
        });
  }
};

std::vector<KeySpec> build() {
  Builder b;
  const Scenario sc;
  b.table("", sc, section_fields(TopSection{}), {});
  b.table("plant", sc, section_fields(PlantSection{}), {});
  {
    b.table("plant.schedule", ScheduleTime{}, fields_of<ScheduleTime>(), {"at_s"});
    walk_fields(
        sc, section_fields(PlantSection{}), {},
        [&](const KeyView& v, const auto& m) {
          for (auto k : kScheduleKeys)
            if (k == v.key) b.add("plant.schedule", v, m, false, true);
        },
        [](auto&&...) {});
  }
  // A datasheet motor needs its sheet's five values (the loader checks them).
  for (KeySpec& k : b.rows)
    if (k.section == "plant.datasheet" && k.key != "rotor_inertia_kgm2" && k.key != "inductance_h") k.required = true;
  b.table("design_plant", sc, section_fields(PlantSection{}), {});
  for (KeySpec& k : b.rows)
    if (k.section == "design_plant.datasheet" && k.key != "rotor_inertia_kgm2" && k.key != "inductance_h") k.required = true;
  b.table("driver", sc, section_fields(DriverSection{}), {});
  b.table("sensor", sc.sensor, fields_of<SensorSpec>(), {});
  b.table("sensor.fault", FaultSpec{}, fields_of<FaultSpec>(), {"at_s", "kind"});
  b.table("reference", ReferenceSpec{}, fields_of<ReferenceSpec>(), {});
  b.table("reference.add", ReferenceComponent<double>{}, fields_of<ReferenceComponent<double>>(), {"type"});
  b.table("reference.waypoint", Waypoint{}, fields_of<Waypoint>(), {"angle_rad"});
  b.table("controller", ControllerKeys{}, fields_of<ControllerKeys>(), {"type"});
  return b.rows;
}

const std::vector<KeySpec>& table() {
  static const std::vector<KeySpec> rows = build();
  return rows;
}

}  // namespace

std::string_view keep_text(std::string text) {
  static std::deque<std::string> store;
  return store.emplace_back(std::move(text));
}

std::string bar_list(std::string_view choices) {
  std::string out;
  for (char c : choices) out += (c == '|') ? std::string(", ") : std::string(1, c);
  return out;
}

/// Text for a Markdown table cell: a '|' (|x| in a formula) escaped so that it does not end the cell.
static std::string markdown_cell(std::string_view text) {
  std::string out;
  for (char c : text) out += (c == '|') ? std::string("\\|") : std::string(1, c);
  return out;
}

std::span<const KeySpec> scenario_schema() noexcept { return table(); }

const KeySpec* find_key(std::string_view section, std::string_view key) noexcept {
  for (const auto& s : table())
    if (s.section == section && s.key == key) return &s;
  return nullptr;
}

std::string allowed_text(const KeySpec& s) {
  switch (s.kind) {
    case ValueKind::string: {
      if (s.choices.empty()) return "any string";
      return "one of: " + bar_list(s.choices);
    }
    case ValueKind::boolean: return "true or false";
    case ValueKind::integer:
      return "integer in [" + number_text(s.min) + ", " + number_text(s.max) + "]";
    case ValueKind::number:
    case ValueKind::number_pair: {
      std::string range = std::string(s.min_open ? "(" : "[") + number_text(s.min) + ", " + number_text(s.max) +
                          (s.max_open ? ")" : "]");
      return s.kind == ValueKind::number_pair ? "two numbers, each in " + range : "number in " + range;
    }
  }
  return {};
}

std::string default_as_text(const KeySpec& s) {
  if (s.required) return "(required)";
  if (!s.default_text.empty() || s.kind == ValueKind::string) return std::string(s.default_text);
  switch (s.kind) {
    case ValueKind::boolean: return s.default_number != 0 ? "true" : "false";
    case ValueKind::number_pair: return "[" + number_text(s.default_number) + ", " + number_text(s.default_second) + "]";
    default: return number_text(s.default_number);
  }
}

bool in_section(std::string_view section, std::string_view wanted) noexcept {
  return section == wanted || (section.size() > wanted.size() && section.substr(0, wanted.size()) == wanted &&
                               section[wanted.size()] == '.');
}

std::vector<std::string_view> schema_sections() {
  std::vector<std::string_view> out;
  for (const auto& s : table())
    if (std::find(out.begin(), out.end(), s.section) == out.end()) out.push_back(s.section);
  return out;
}

std::string schema_markdown() { return schema_markdown(std::nullopt); }

std::string schema_markdown(std::optional<std::string_view> only) {
  std::ostringstream os;
  if (!only) os << "# Scenario keys\n\n"
        "Generated by `dcservo keys > docs/scenario-keys.md` from the field lists of the parameter structs "
        "(`include/dcservo/parameter_fields.hpp`, sections in `include/dcservo/scenario/scenario_sections.hpp`); "
        "`tests/scenario/scenario_schema_test.cpp` fails when this file is out of date.\n"
        "Units are in the key names. An unknown key, or a key that does not apply where it is written "
        "(\"applies to\": the values of the section's `type`, `method`, `model` or `kind` it needs), is an "
        "error naming its line.\n"
        "A scenario can also start from other files with a top-level `extends = \"PATH\"` (or an array of "
        "paths): docs/scenario.md, \"Extending a scenario\".\n";
  std::string_view current = "\x01";
  for (const auto& s : table()) {
    if (only && !in_section(s.section, *only)) continue;
    if (s.section != current) {
      current = s.section;
      std::string title = current.empty() ? std::string("top level") : "[" + std::string(current) + "]";
      if (current == "plant.schedule" || current == "reference.add" || current == "reference.waypoint" || current == "controller" ||
          current == "sensor.fault")
        title = "[[" + std::string(current) + "]]";
      os << "\n## " << title << "\n\n";
      if (current == "design_plant")
        os << "Optional: the plant the LQR is designed on and Eq. 40 prices with, in the keys of [plant]: a plant of "
              "its own from its own preset (not an edit of [plant]), rigid, an attachment or added inertia only when "
              "written here (docs/model.md §8). Without it, the nominal plant derived from [plant].\n\n";
      os << "| key | allowed | default | unit | applies to | meaning |\n|---|---|---|---|---|---|\n";
    }
    os << "| `" << s.key << "` | " << allowed_text(s) << " | " << default_as_text(s) << " | " << s.unit << " | "
       << (s.applies_to.empty() ? std::string("all") : bar_list(s.applies_to)) << " | " << markdown_cell(s.doc) << " |\n";
  }
  return os.str();
}

}  // namespace dcservo::io
