#include "dcservo/run/figures_table.hpp"

#include <string>
#include <string_view>

#include "dcservo/os/safe_text.hpp"

namespace dcservo::io {

namespace {

struct Column {
  std::string_view header;
  std::string_view figure;  // key in summary.json
  double scale;
};
constexpr Column kColumns[] = {
    {"rms_error_deg", "rms_error_deg", 1.0},         {"max_abs_error_deg", "max_abs_error_deg", 1.0},
    {"energy_paper_j", "energy_paper_j", 1.0},       {"energy_electrical_j", "energy_electrical_j", 1.0},
    {"saturation_%", "saturation_fraction", 100.0},  {"faults", "fault_count", 1.0},
};

std::string cell(const nlohmann::json& v, double scale) {
  if (v.is_null()) return "—";
  if ((v.is_number_integer() || v.is_number_unsigned()) && scale == 1.0) return v.dump();  // counts
  if (v.is_number()) return significant(scale * v.get<double>());
  if (v.is_string()) return safe_text(v.get<std::string>());
  return v.dump();
}

}  // namespace

TextTable figures_table(const nlohmann::json& controllers) {
  TextTable t;
  t.header = {"controller", "type"};
  for (const Column& c : kColumns) t.header.emplace_back(c.header);
  for (const auto& c : controllers) {
    std::vector<std::string> row{cell(c.value("name", nlohmann::json()), 1.0), cell(c.value("type", nlohmann::json()), 1.0)};
    for (const Column& col : kColumns) {
      const auto it = c.find(std::string(col.figure));
      row.push_back(it == c.end() ? "—" : cell(*it, col.scale));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace dcservo::io
