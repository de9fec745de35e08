// Tests of the move and table references through the scenario loader and a
// run (docs/model.md §3, §9): [[reference.waypoint]] builds the profile whose
// arrival times are the closed forms; a move's rows in "moves" are its
// segments and their energies add up to the run's; a table CSV is read
// relative to the scenario, its digest in provenance, its errors naming the
// row; keys that do not apply fail; a sweep key reference.waypoint.N.angle_rad
// resolves; reaching = "aware" settles a step sooner than "paper".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/provenance.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "test_files.hpp"

namespace dcservo {
namespace {

const std::string kMove = R"(
duration_s = 4.0
[plant]
attachment = "disk"
[reference]
type = "move"
max_velocity_rad_per_s = 3.0
max_acceleration_rad_per_s2 = 30.0
[[reference.waypoint]]
angle_rad = 1.0
dwell_s = 1.0
[[reference.waypoint]]
angle_rad = 0.2
max_velocity_rad_per_s = 1.0
[[controller]]
type = "lqr"
)";

TEST(MoveScenario, WaypointsBuildTheProfileAndTheMovesRows) {
  const io::Scenario sc = io::load_scenario_string(kMove, "move.toml");
  ASSERT_EQ(sc.reference_type, ReferenceKind::move);
  const auto segments = sc.move_segments();
  ASSERT_EQ(segments.size(), 2u);
  const double t1 = move_duration_s(1.0, 3.0, 30.0), t2 = move_duration_s(0.8, 1.0, 30.0);
  EXPECT_NEAR(segments[0].arrive_s, t1, 1e-12);
  EXPECT_NEAR(segments[1].start_s, t1 + 1.0, 1e-12);
  EXPECT_NEAR(segments[1].arrive_s, t1 + 1.0 + t2, 1e-12);
  EXPECT_DOUBLE_EQ(segments[1].end_s, 4.0);
  EXPECT_DOUBLE_EQ(sc.reference.evaluate(3.9).angle_rad, 0.2);
  EXPECT_EQ(sc.reference.evaluate(3.9).segment, 2u);

  const io::ScenarioResult r = io::run_scenario(sc, false);
  const auto& moves = r.controllers[0].moves;
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_EQ(moves[0].samples + moves[1].samples, r.controllers[0].figures.samples);
  EXPECT_NEAR(moves[0].energy_paper_j + moves[1].energy_paper_j, r.controllers[0].figures.energy_paper_j,
              1e-9 * std::abs(r.controllers[0].figures.energy_paper_j));
  EXPECT_NEAR(moves[0].energy_electrical_j + moves[1].energy_electrical_j, r.controllers[0].figures.energy_electrical_j,
              1e-9 * std::abs(r.controllers[0].figures.energy_electrical_j));
  EXPECT_TRUE(std::isfinite(moves[0].settling_time_s));  // LQR tracks a profiled move
  const nlohmann::json j = io::controller_json(r.controllers[0]);
  ASSERT_TRUE(j.contains("moves"));
  EXPECT_EQ(j["moves"].size(), 2u);
  EXPECT_EQ(j["moves"][1]["segment"], 2);
}

TEST(MoveScenario, StepHasOneRowAndParametersDoNotApplyElsewhere) {
  const io::Scenario sc = io::load_scenario_string(
      "duration_s = 1.0\n[reference]\ntype = \"step\"\namplitude_rad = 0.5\nstart_s = 0.2\n[[controller]]\ntype = \"pid\"\n",
      "step.toml");
  const auto segments = sc.move_segments();
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_DOUBLE_EQ(segments[0].start_s, 0.2);
  EXPECT_DOUBLE_EQ(segments[0].target_rad, 0.5);
  EXPECT_EQ(sc.reference.evaluate(0.1).segment, 0u);
  EXPECT_EQ(sc.reference.evaluate(0.3).segment, 1u);
  // No moves rows for a sine; waypoints and limits do not apply to it.
  const std::string sine = "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
  EXPECT_TRUE(io::load_scenario_string(sine, "s.toml").move_segments().empty());
  EXPECT_THROW((void)io::load_scenario_string("[reference]\ntype = \"sine\"\nmax_velocity_rad_per_s = 1.0\n[[controller]]\ntype = \"pid\"\n",
                                              "s.toml"),
               io::ConfigError);
  EXPECT_THROW((void)io::load_scenario_string(
                   "[reference]\ntype = \"sine\"\n[[reference.waypoint]]\nangle_rad = 1.0\n[[controller]]\ntype = \"pid\"\n", "s.toml"),
               io::ConfigError);
  // A move needs its limits and a waypoint.
  try {
    (void)io::load_scenario_string("[reference]\ntype = \"move\"\nmax_acceleration_rad_per_s2 = 1.0\n[[reference.waypoint]]\n"
                                   "angle_rad = 1.0\n[[controller]]\ntype = \"pid\"\n",
                                   "m.toml");
    FAIL() << "accepted a move without max_velocity_rad_per_s";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_velocity_rad_per_s"), std::string::npos) << e.what();
  }
}

TEST(MoveScenario, TableReadRelativeWithDigestAndRowErrors) {
  const auto dir = test::fresh_test_folder("move_scenario");
  {
    std::ofstream csv(dir / "ref.csv");
    csv << "t_s,angle_rad,velocity_rad_per_s\n";
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.05 * i;
      csv << t << "," << std::sin(3.0 * t) << "," << 3.0 * std::cos(3.0 * t) << "\n";
    }
  }
  const std::string toml = "duration_s = 2.0\n[reference]\ntype = \"table\"\npath = \"ref.csv\"\n[[controller]]\ntype = \"lqr\"\n";
  {
    std::ofstream f(dir / "table.toml");
    f << toml;
  }
  const io::Scenario sc = io::load_scenario_file((dir / "table.toml").string());
  ASSERT_TRUE(sc.prepared_reference);
  EXPECT_EQ(sc.prepared_reference->table.size(), 41u);
  EXPECT_TRUE(sc.prepared_reference->table_has_velocity);
  EXPECT_NEAR(sc.reference.evaluate(1.0).angle_rad, std::sin(3.0), 1e-5);
  const io::ScenarioResult r = io::run_scenario(sc, false);
  const nlohmann::json p = io::provenance_json(r);
  ASSERT_TRUE(p.contains("reference_table"));
  EXPECT_EQ(p["reference_table"]["digest"].get<std::string>().rfind("fnv1a64:", 0), 0u);
  // A copy of the scenario shares the prepared table: its reference still evaluates.
  io::Scenario copy = sc;
  EXPECT_EQ(copy.reference.evaluate(0.5), sc.reference.evaluate(0.5));

  // Errors name the file and row.
  {
    std::ofstream csv(dir / "bad.csv");
    csv << "t_s,angle_rad\n0.0,0.0\n0.1,0.2\n0.1,0.3\n";
  }
  try {
    (void)io::load_scenario_string("[reference]\ntype = \"table\"\npath = \"bad.csv\"\n[[controller]]\ntype = \"lqr\"\n",
                                   (dir / "t.toml").string());
    FAIL() << "accepted a non-increasing time";
  } catch (const io::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.csv"), std::string::npos) << m;
    EXPECT_NE(m.find("row 4"), std::string::npos) << m;
  }
  {
    std::ofstream csv(dir / "nan.csv");
    csv << "t_s,angle_rad\n0.0,0.0\n0.1,nan\n";
  }
  EXPECT_THROW((void)io::load_scenario_string("[reference]\ntype = \"table\"\npath = \"nan.csv\"\n[[controller]]\ntype = \"lqr\"\n",
                                              (dir / "t.toml").string()),
               io::ConfigError);
  // A folder is refused by the bounded reader.
  std::filesystem::create_directories(dir / "folder.csv");
  EXPECT_THROW((void)io::load_scenario_string("[reference]\ntype = \"table\"\npath = \"folder.csv\"\n[[controller]]\ntype = \"lqr\"\n",
                                              (dir / "t.toml").string()),
               io::ConfigError);
}

// A 1-rad step (no load; the robust estimator): with reaching = "aware" the
// adaptive SMC reaches the surface within T_r, so it settles sooner than with
// the paper's rule (docs/moves.md has the numbers, and the loaded case where
// neither settles).
TEST(MoveScenario, AwareReachingSettlesAStepSooner) {
  const std::string base = R"(
duration_s = 2.0
sample_time_s = 0.001
[sensor]
model = "encoder"
[reference]
type = "step"
amplitude_rad = 1.0
[[controller]]
type = "smc-adaptive"
[controller.estimator]
method = "robust"
[[controller]]
type = "smc-adaptive"
name = "aware"
reaching = "aware"
[controller.estimator]
method = "robust"
)";
  const io::ScenarioResult r = io::run_scenario(io::load_scenario_string(base, "step.toml"), false);
  const double paper = r.controllers[0].moves.at(0).settling_time_s, aware = r.controllers[1].moves.at(0).settling_time_s;
  ASSERT_TRUE(std::isfinite(aware));
  ASSERT_TRUE(std::isfinite(paper));
  EXPECT_LT(aware, paper);
}

}  // namespace
}  // namespace dcservo
