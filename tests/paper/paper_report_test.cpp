// The paper report's honesty (paper.hpp): estimator health beside each
// verdict and "holds, but" by the documented bounds, the paper's stated
// numbers beside ours, shortened runs marked, plotting failures keeping the data.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <gtest/gtest.h>

#include "dcservo/paper/paper.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo::io;

const PaperReport& shortened_report() {
  static const PaperReport r = [] {
    PaperOptions o;
    o.duration_s = 0.3;
    return compute_paper(o);
  }();
  return r;
}

void set_smcs(PaperReport& r, const std::string& profile, double saturation, double estimate_error_pct) {
  for (auto& c : r.cases)
    if (c.profile == profile)
      for (auto& k : c.result.controllers)
        if (k.figures.has_estimates) {
          k.figures.saturation_fraction = saturation;
          k.figures.final_a_error_pct = k.figures.final_b_error_pct = estimate_error_pct;
        }
}

const Claim& claim(const PaperReport& r, const std::string& id, const std::string& profile) {
  for (const auto& c : r.claims)
    if (c.id == id && c.profile == profile) return c;
  throw std::logic_error("no claim " + id);
}

TEST(PaperReport, HealthyEstimatorGivesPlainVerdict) {
  PaperReport r = shortened_report();
  r.claims.clear();
  set_smcs(r, "encoder", 0.0, 10.0);
  evaluate_paper_claims(r);
  for (const auto& c : r.claims)
    if (c.profile == "encoder") {
      EXPECT_EQ(c.verdict, c.holds ? Verdict::holds : Verdict::fails) << c.id;
      EXPECT_TRUE(c.caveat.empty());
      EXPECT_DOUBLE_EQ(c.health.b_error_pct, 10.0);
    }
}

TEST(PaperReport, HoldsButWhenEstimatesOrSaturationAreOutOfBounds) {
  PaperReport r = shortened_report();
  for (const auto& [sat, err, says] : {std::tuple{0.0, HealthBounds::estimate_error_pct * 1.5, "estimator is off"},
                                       std::tuple{HealthBounds::saturation_pct / 100 * 1.5, 0.0, "saturates"}}) {
    r.claims.clear();
    set_smcs(r, "ideal", sat, err);
    evaluate_paper_claims(r);
    const Claim& c = claim(r, "adaptive_saves_energy", "ideal");
    ASSERT_TRUE(c.holds) << "the energy claim holds on the ideal profile";
    EXPECT_EQ(c.verdict, Verdict::holds_but);
    EXPECT_NE(c.caveat.find(says), std::string::npos) << c.caveat;
    render_paper_tables(r);
    EXPECT_NE(r.tables_markdown.find(std::string(kHoldsAtPaperGains) + ", but " + c.caveat), std::string::npos);
    EXPECT_NE(r.tables_html.find("class=\"holds-but\""), std::string::npos);
  }
  // Just inside both bounds: a plain "holds".
  r.claims.clear();
  set_smcs(r, "ideal", HealthBounds::saturation_pct / 100, HealthBounds::estimate_error_pct);
  evaluate_paper_claims(r);
  EXPECT_EQ(claim(r, "adaptive_saves_energy", "ideal").verdict, Verdict::holds);
}

TEST(PaperReport, EstimatorHealthIsTheWorstOverTheClaimsRuns) {
  const PaperReport& r = shortened_report();
  const Claim& c = claim(r, "adaptive_accuracy", "encoder");
  double worst_b = 0, worst_sat = 0;
  for (const auto& pc : r.cases)
    if (pc.profile == "encoder")
      for (const auto& k : pc.result.controllers)
        if (k.spec.name == "smc-adaptive") {
          worst_b = std::max(worst_b, std::fabs(k.figures.final_b_error_pct));
          worst_sat = std::max(worst_sat, 100 * k.figures.saturation_fraction);
        }
  EXPECT_DOUBLE_EQ(c.health.b_error_pct, worst_b);
  EXPECT_DOUBLE_EQ(c.health.saturation_pct, worst_sat);
  EXPECT_GT(c.health.b_true, 0.0);
}

TEST(PaperReport, StatedNumbersBesideOursWithTheDifference) {
  const PaperReport& r = shortened_report();
  const Claim& c = claim(r, "adaptive_saves_energy", "ideal");
  EXPECT_EQ(c.paper_value, PaperStated::average_saving_pct);
  EXPECT_TRUE(std::isfinite(c.our_value));
  for (const std::string* page : {&r.tables_markdown, &r.tables_html}) {
    EXPECT_NE(page->find("18.72 %"), std::string::npos);
    EXPECT_NE(page->find("≤ 2°"), std::string::npos);
    EXPECT_NE(page->find("≤ 5°"), std::string::npos);
    EXPECT_NE(page->find("difference"), std::string::npos);
  }
  const auto& j = r.summary["claims"][0];
  EXPECT_DOUBLE_EQ(j["difference"].get<double>(), j["our_value"].get<double>() - j["paper_value"].get<double>());
  EXPECT_TRUE(j.contains("estimator_health"));
}

TEST(PaperReport, ShortenedRunMarkedInEveryTableAndPage) {
  const PaperReport& r = shortened_report();
  EXPECT_TRUE(r.shortened());
  EXPECT_TRUE(r.summary["provenance"]["shortened"].get<bool>());
  // Every table heading (###) and the page title carry the mark.
  const std::string mark = "shortened run: 0.3 s of 10 s";
  std::istringstream lines(r.tables_markdown);
  std::size_t headings = 0;
  for (std::string line; std::getline(lines, line);)
    if (line.starts_with("### ") || line.starts_with("# ")) {
      ++headings;
      EXPECT_NE(line.find(mark), std::string::npos) << line;
    }
  EXPECT_GE(headings, 13u);
  EXPECT_NE(r.tables_html.find("class=\"shortened\""), std::string::npos);
  PaperReport unshortened = r;
  unshortened.duration_s = unshortened.scenario_duration_s;
  render_paper_tables(unshortened);
  EXPECT_EQ(unshortened.tables_markdown.find("shortened run"), std::string::npos);
  EXPECT_EQ(unshortened.tables_html.find("class=\"shortened\""), std::string::npos);
}

TEST(PaperReport, NoZeroForNonZeroEnergies) {
  const PaperReport& r = shortened_report();
  EXPECT_EQ(r.tables_markdown.find("0.000 "), std::string::npos);
  EXPECT_EQ(r.tables_markdown.find("| 0.000 |"), std::string::npos);
  EXPECT_EQ(r.tables_markdown.find("nan "), std::string::npos);
  EXPECT_EQ(r.tables_markdown.find("| nan"), std::string::npos);
  EXPECT_EQ(r.tables_markdown.find("-nan"), std::string::npos);
}

TEST(PaperReport, PlottingFailureKeepsTheDataAndSaysSo) {
  const fs::path out = fs::temp_directory_path() / ("dcservo_paper_plotfail_" + std::to_string(::getpid()));
  fs::remove_all(out);
  PaperOptions o;
  o.out = out;
  o.duration_s = 0.05;
  o.python = "/bin/false";  // an interpreter that fails
  const PaperReport r = run_paper(o);
  EXPECT_FALSE(r.plot_error.empty());
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "tables.md"));
  EXPECT_TRUE(fs::exists(out / "tables.html"));
  EXPECT_TRUE(fs::exists(out / "encoder" / "case-2-2" / "smc-adaptive.csv"));
  std::ifstream in(out / "summary.json");
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find("\"plot_error\""), std::string::npos);
  std::ifstream case_in(out / "ideal" / "case-1-1" / "summary.json");
  std::stringstream cs;
  cs << case_in.rdbuf();
  EXPECT_NE(cs.str().find("\"shortened\": true"), std::string::npos);
  fs::remove_all(out);
}

}  // namespace
