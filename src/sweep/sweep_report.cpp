#include "dcservo/sweep/sweep_report.hpp"

#include <cmath>
#include <limits>

#include "dcservo/sweep/sweep.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {
namespace {

double number(const nlohmann::json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
std::string run_of(const nlohmann::json& v) {
  return v.is_number_unsigned() ? std::to_string(v.get<std::uint64_t>()) : std::string("—");
}

}  // namespace

std::string sweep_terminal_table(const nlohmann::json& summary) {
  TextTable t;
  t.header = {"controller", "rows", "diverged", "rms_error_deg p50", "p95", "max (run)", "energy_paper_j p50", "p95"};
  for (const auto& c : summary.at("controllers")) {
    const auto& rms = c.at("figures").at("rms_error_deg");
    const auto& e = c.at("figures").at("energy_paper_j");
    t.rows.push_back({c.at("name").get<std::string>(), std::to_string(c.at("rows").get<std::uint64_t>()),
                      std::to_string(c.at("diverged").get<std::uint64_t>()), significant(number(rms["p50"])),
                      significant(number(rms["p95"])), significant(number(rms["max"])) + " (" + run_of(rms["worst_run"]) + ")",
                      significant(number(e["p50"])), significant(number(e["p95"]))});
  }
  return t.plain();
}

std::string sweep_tables_html(const nlohmann::json& summary) {
  const auto& controllers = summary.at("controllers");
  if (controllers.empty()) return {};
  std::string html = "<div class=\"tables\">";
  for (const std::string_view name : sweep_figure_names()) {
    const std::string figure(name);
    if (!controllers.front().at("figures").contains(figure)) continue;
    TextTable t;
    t.caption = figure;
    t.header = {"controller", "mean", "std", "min", "p5", "p50", "p95", "max", "worst run"};
    for (const auto& c : controllers) {
      const auto& s = c.at("figures").at(figure);
      t.rows.push_back({c.at("name").get<std::string>(), significant(number(s["mean"])), significant(number(s["std"])),
                        significant(number(s["min"])), significant(number(s["p5"])), significant(number(s["p50"])),
                        significant(number(s["p95"])), significant(number(s["max"])), run_of(s["worst_run"])});
    }
    html += t.html("figures");
  }
  return html + "</div>\n";
}

}  // namespace dcservo::io
