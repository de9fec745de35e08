// `dcservo paper` end to end on a shortened duration: every case of
// scenarios/paper/ under every profile, every table row, every claim, and the
// figures of every written CSV recomputed from its series (docs/model.md §9).
#include "dcservo/paper/paper.hpp"
#include "dcservo/run/results_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "dcservo/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo::io;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The CSV's columns by header name.
std::map<std::string, std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream h(line); std::getline(h, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    for (const auto& name : names) {
      std::string cell;
      std::getline(row, cell, ',');
      columns[name].push_back(std::stod(cell));
    }
  }
  return columns;
}

/// The figures of docs/model.md §9 from a series, by their formulas: RMS and max |θ_d − θ| (true θ)
/// in degrees, and Eq. 40 with the preset's nominal R and k_m; `scale` bounds Eq. 40's rounding.
struct Recomputed {
  double rms_error_deg = 0, max_abs_error_deg = 0, energy_paper_j = 0, scale = 0;
};
Recomputed recompute(const std::map<std::string, std::vector<double>>& c, double sample_time_s) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const double r = dcservo::QubeServo2::resistance_ohm, km = dcservo::QubeServo2::backemf_constant_v_s_per_rad;
  const auto& ref = c.at("theta_ref_rad");
  const auto& theta = c.at("theta_rad");
  const auto& v = c.at("voltage_v");
  const auto& w = c.at("omega_meas_rad_per_s");
  Recomputed out;
  double sum_sq = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double e = ref[k] - theta[k];
    sum_sq += e * e;
    out.max_abs_error_deg = std::max(out.max_abs_error_deg, std::fabs(e) * kDeg);
    out.energy_paper_j += v[k] * (v[k] - km * w[k]) / r * sample_time_s;
    out.scale += std::fabs(v[k]) * (std::fabs(v[k]) + km * std::fabs(w[k])) / r * sample_time_s;
  }
  out.rms_error_deg = std::sqrt(sum_sq / double(ref.size())) * kDeg;
  return out;
}

/// Each paper case as its file defines it.
std::vector<Scenario> paper_cases() {
  std::vector<Scenario> out;
  for (const auto& e : paper_scenarios()) out.push_back(load_scenario_string(e.text, e.path));
  return out;
}

bool plotting_available() {
  return fs::exists(fs::path(DCSERVO_SOURCE_DIR) / "python/dcservo/plot.py") &&
         std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

TEST(Paper, ComputesEveryCaseProfileAndClaim) {
  PaperOptions o;
  o.duration_s = 0.3;
  const PaperReport r = compute_paper(o);
  const std::vector<Scenario> cases = paper_cases();
  const std::vector<std::string> profiles = paper_profiles();
  ASSERT_EQ(cases.size(), 4u) << "Table 5 has four cases";
  ASSERT_EQ(r.cases.size(), cases.size() * profiles.size());
  for (std::size_t n = 0; n < r.cases.size(); ++n) {
    const PaperCaseResult& c = r.cases[n];
    const Scenario& written = cases[n % cases.size()];
    EXPECT_EQ(c.profile, profiles[n / cases.size()]);
    EXPECT_EQ(std::string(to_string(c.result.scenario.sensor.model)), c.profile) << "the profile is the sensor model";
    ASSERT_EQ(c.result.controllers.size(), written.controllers.size());
    for (std::size_t k = 0; k < written.controllers.size(); ++k) {
      const ControllerResult& run = c.result.controllers[k];
      EXPECT_EQ(run.spec.name, written.controllers[k].name);
      EXPECT_EQ(run.figures.samples, 300u);
      EXPECT_GE(run.figures.energy_electrical_j, 0.0) << "a motor started at rest cannot return net energy";
      std::map<std::string, std::vector<double>> series;
      for (const char* name : {"theta_ref_rad", "theta_rad", "voltage_v", "omega_meas_rad_per_s"})
        series[name] = run.trace.column(name);
      const Recomputed f = recompute(series, written.sample_time_s);
      EXPECT_NEAR(run.figures.rms_error_deg, f.rms_error_deg, 1e-9 * f.rms_error_deg) << c.case_id << " " << run.spec.name;
      EXPECT_DOUBLE_EQ(run.figures.max_abs_error_deg, f.max_abs_error_deg) << c.case_id << " " << run.spec.name;
      EXPECT_NEAR(run.figures.energy_paper_j, f.energy_paper_j, 1e-9 * f.scale) << c.case_id << " " << run.spec.name;
    }
  }
  EXPECT_EQ(r.claims.size(), 4u * profiles.size());
  for (const auto& k : cases.front().controllers) {
    const std::string row = "| " + k.name + " |";
    std::size_t count = 0;
    for (std::size_t pos = r.tables_markdown.find(row); pos != std::string::npos; pos = r.tables_markdown.find(row, pos + 1))
      ++count;
    EXPECT_EQ(count, 6u * profiles.size()) << row << " must appear in 6 tables per profile";
  }
  EXPECT_NE(r.tables_markdown.find("Table 7"), std::string::npos);
  EXPECT_NE(r.tables_markdown.find("Table 8"), std::string::npos);
}

TEST(Paper, ClaimVerdictsFollowTheNumbers) {
  PaperOptions o;
  o.duration_s = 0.3;
  const PaperReport r = compute_paper(o);
  for (const auto& claim : r.claims) {
    if (claim.id != "adaptive_saves_energy") continue;
    bool all_lower = true;
    for (const auto& c : r.cases) {
      if (c.profile != claim.profile) continue;
      double fixed = 0, adaptive = 0;
      for (const auto& k : c.result.controllers) {
        if (k.spec.type() == ControllerType::smc_fixed) fixed = k.figures.energy_paper_j;
        if (k.spec.type() == ControllerType::smc_adaptive) adaptive = k.figures.energy_paper_j;
      }
      all_lower = all_lower && adaptive < fixed;
    }
    EXPECT_EQ(claim.holds, all_lower) << claim.profile;
  }
}

TEST(Paper, WritesEveryFile) {
  const fs::path out = fs::temp_directory_path() / ("dcservo_paper_test_" + std::to_string(::getpid()));
  fs::remove_all(out);
  PaperOptions o;
  o.out = out;
  o.duration_s = 0.3;
  o.plots = plotting_available();
  (void)run_paper(o);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "tables.md"));
  const std::string summary = read(out / "summary.json");
  EXPECT_NE(summary.find("\"claims\""), std::string::npos);
  EXPECT_NE(summary.find("\"energy_paper_j\""), std::string::npos);
  EXPECT_NE(summary.find("\"diverged\": false"), std::string::npos) << "the top level says whether any run diverged";
  {  // the CSVs streamed during the run equal those of the in-memory traces
    const PaperReport memory = compute_paper(o);
    for (const auto& c : memory.cases)
      for (const auto& k : c.result.controllers) {
        std::ostringstream csv;
        write_csv(csv, k.trace);
        EXPECT_TRUE(read(out / c.profile / c.case_id / (file_slug(k.spec.name) + ".csv")) == csv.str())
            << c.profile << "/" << c.case_id << "/" << k.spec.name;
      }
  }
  const std::vector<Scenario> cases = paper_cases();
  for (const std::string& profile : paper_profiles())
    for (std::size_t n = 0; n < cases.size(); ++n) {
      const fs::path dir = out / profile / paper_scenarios()[n].id;
      ASSERT_TRUE(fs::exists(dir / "summary.json")) << dir;
      const nlohmann::json summary_case = nlohmann::json::parse(read(dir / "summary.json"));
      ASSERT_EQ(summary_case["controllers"].size(), cases[n].controllers.size()) << dir;
      for (std::size_t k = 0; k < cases[n].controllers.size(); ++k) {
        const nlohmann::json& figures = summary_case["controllers"][k];
        const fs::path csv = dir / (cases[n].controllers[k].name + ".csv");
        ASSERT_TRUE(fs::exists(csv)) << csv;
        ASSERT_EQ(figures["name"], cases[n].controllers[k].name);
        const auto series = read_csv(csv);
        EXPECT_EQ(series.at("t_s").size(), 300u) << csv;
        // The CSV holds 10 significant digits: the figures agree to that.
        const Recomputed f = recompute(series, cases[n].sample_time_s);
        EXPECT_NEAR(figures["rms_error_deg"].get<double>(), f.rms_error_deg, 1e-8 * f.rms_error_deg) << csv;
        EXPECT_NEAR(figures["max_abs_error_deg"].get<double>(), f.max_abs_error_deg, 1e-8 * f.max_abs_error_deg) << csv;
        EXPECT_NEAR(figures["energy_paper_j"].get<double>(), f.energy_paper_j, 1e-8 * f.scale) << csv;
      }
      if (o.plots) {
        for (const char* fig : {"fig_angle.png", "fig_error.png", "fig_estimates.png", "fig_rho.png",
                                "fig_voltage.png", "fig_phase.png", "fig_energy.png"}) {
          EXPECT_TRUE(fs::exists(dir / fig)) << dir / fig;
        }
      }
    }
  if (o.plots) {
    EXPECT_TRUE(fs::exists(out / "report.html"));
  } else {
    std::cout << "[ NOTE ] plotting module or matplotlib absent: figures not checked\n";
  }
  // Nothing but the target folder is left behind (the staging folder was renamed).
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("." + out.filename().string() + ".partial"), std::string::npos);
  fs::remove_all(out);
}

}  // namespace
