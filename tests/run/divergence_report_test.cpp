// Tests of divergence_report.hpp, the decision `dcservo run` and `dcservo
// paper` share: nothing diverged → status 0 and silence; a diverged
// controller → one warning line naming it (and for the paper its case and
// profile) with the time, status 3, or 0 with --allow-divergence. The paper's
// cases cannot be made to diverge through its interface, so the paper path is
// checked on a report with one diverged controller.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "dcservo/run/divergence_report.hpp"
#include "dcservo/paper/paper.hpp"

namespace {

using namespace dcservo::io;

ControllerResult controller(const std::string& name, std::optional<double> diverged_at_s) {
  ControllerResult c;
  c.spec.name = name;
  c.diverged_at_s = diverged_at_s;
  return c;
}

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

TEST(DivergenceReport, NothingDivergedIsStatusZeroAndSilent) {
  ScenarioResult r;
  r.controllers = {controller("pid", std::nullopt), controller("lqr", std::nullopt)};
  std::ostringstream err;
  EXPECT_EQ(report_divergence(diverged_runs(r), false, err), 0);
  EXPECT_EQ(err.str(), "");
}

TEST(DivergenceReport, ADivergedControllerIsOneLineAndStatusThree) {
  ScenarioResult r;
  r.controllers = {controller("pid", std::nullopt), controller("fast smc", 1.25)};
  std::ostringstream err;
  EXPECT_EQ(report_divergence(diverged_runs(r), false, err), kDivergedStatus);
  EXPECT_EQ(kDivergedStatus, 3);
  EXPECT_EQ(lines(err.str()), 1u) << err.str();
  EXPECT_NE(err.str().find("controller 'fast smc' diverged at t = 1.25 s"), std::string::npos) << err.str();
  std::ostringstream allowed;
  EXPECT_EQ(report_divergence(diverged_runs(r), true, allowed), 0);
  EXPECT_EQ(allowed.str(), err.str()) << "allowed, it still says so";
}

TEST(DivergenceReport, ThePaperNamesTheCaseAndProfile) {
  PaperReport report;
  ScenarioResult fine, diverged;
  fine.controllers = {controller("pid", std::nullopt)};
  diverged.controllers = {controller("pid", std::nullopt), controller("smc-adaptive", 0.5)};
  report.cases = {{"case-1-1", "ideal", fine}, {"case-2-2", "encoder", diverged}};
  const auto runs = diverged_runs(report);
  ASSERT_EQ(runs.size(), 1u);
  std::ostringstream err;
  EXPECT_EQ(report_divergence(runs, false, err), 3);
  EXPECT_EQ(lines(err.str()), 1u) << err.str();
  EXPECT_NE(err.str().find("controller 'smc-adaptive' in case-2-2 (sensor encoder) diverged at t = 0.5 s"), std::string::npos)
      << err.str();
  report.cases.pop_back();
  EXPECT_TRUE(diverged_runs(report).empty());
}

TEST(DivergenceReport, NamesAreEscapedForTheTerminal) {
  ScenarioResult r;
  r.controllers = {controller("evil\x1b[2J", 0.1)};
  std::ostringstream err;
  (void)report_divergence(diverged_runs(r), false, err);
  EXPECT_EQ(err.str().find('\x1b'), std::string::npos) << err.str();
}

}  // namespace
