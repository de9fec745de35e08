// `dcservo paper` end to end on a shortened duration: every file, every table
// row, every claim.
#include "dcservo/io/paper.hpp"
#include "dcservo/io/results_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace dcservo::io;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool plotting_available() {
  return fs::exists(fs::path(DCSERVO_SOURCE_DIR) / "python/dcservo/plot.py") &&
         std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

TEST(Paper, ComputesEveryCaseProfileAndClaim) {
  PaperOptions o;
  o.duration_s = 0.3;
  const PaperReport r = compute_paper(o);
  ASSERT_EQ(r.cases.size(), 8u);  // 4 cases × 2 profiles
  for (const auto& c : r.cases) {
    ASSERT_EQ(c.result.controllers.size(), 4u);
    for (const auto& k : c.result.controllers) {
      EXPECT_EQ(k.figures.samples, 300u);
      EXPECT_TRUE(std::isfinite(k.figures.rms_error_deg));
      EXPECT_GE(k.figures.energy_electrical_j, 0.0) << "a motor started at rest cannot return net energy";
    }
  }
  EXPECT_EQ(r.claims.size(), 8u);  // 4 claims × 2 profiles
  for (const char* row : {"| smc-fixed |", "| smc-adaptive |", "| lqr |", "| pid |"}) {
    std::size_t count = 0;
    for (std::size_t pos = r.tables_markdown.find(row); pos != std::string::npos; pos = r.tables_markdown.find(row, pos + 1))
      ++count;
    EXPECT_EQ(count, 12u) << row << " must appear in 6 tables × 2 profiles";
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
        if (k.spec.name == "smc-fixed") fixed = k.figures.energy_paper_j;
        if (k.spec.name == "smc-adaptive") adaptive = k.figures.energy_paper_j;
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
  for (const char* profile : {"ideal", "encoder"})
    for (const char* c : {"case-1-1", "case-1-2", "case-2-1", "case-2-2"}) {
      const fs::path dir = out / profile / c;
      EXPECT_TRUE(fs::exists(dir / "summary.json")) << dir;
      for (const char* k : {"smc-fixed", "smc-adaptive", "lqr", "pid"}) {
        const fs::path csv = dir / (std::string(k) + ".csv");
        ASSERT_TRUE(fs::exists(csv)) << csv;
        std::ifstream in(csv);
        std::string line;
        std::size_t lines = 0;
        while (std::getline(in, line)) ++lines;
        EXPECT_EQ(lines, 301u) << csv;  // header + 300 samples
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
