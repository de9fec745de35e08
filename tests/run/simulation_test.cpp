// Tests of src/run/simulation.cpp (dcservo/run/simulation.hpp): the poll schedule
// of io::run_controller, a throwing poll, and the reference table the
// controllers of a scenario share (io::reference_table): when there is one,
// and that the runs are the same with and without it, in double and float,
// with sensor faults, sample-time jitter and a plant schedule; and that a run
// that records nothing (its own loop, the record in registers) has the figures
// of the same run recorded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {
namespace {

// Everything that makes step 0–5 differ from the plain case: encoder, two
// sensor faults, jitter, a plant change, and a PID beside the adaptive SMC.
std::string busy_scenario(double duration_s) {
  return "duration_s = " + std::to_string(duration_s) + R"(
[plant]
attachment = "none"
[[plant.schedule]]
at_s = 0.6
attachment = "disk"
[sensor]
model = "encoder"
jitter_s = 0.0001
jitter_seed = 5
[[sensor.fault]]
at_s = 0.3
duration_s = 0.01
kind = "nan"
[[sensor.fault]]
at_s = 0.9
kind = "glitch"
glitch_counts = 200
[reference]
type = "sine"
[[controller]]
type = "smc-adaptive"
[[controller]]
type = "pid"
)";
}

TEST(RunController, PollsBeforeSampleZeroAndBeforeEveryKPollSamplesUntilTheEnd) {
  const Scenario sc = load_scenario_string(busy_scenario(10.0), "busy");  // 10 000 samples
  std::uint64_t samples = 0;
  std::vector<std::uint64_t> polled_at;
  const ControllerResult r = run_controller<double>(
      sc, 0, [&samples](const SignalValues&) { ++samples; }, [&] { polled_at.push_back(samples); });
  EXPECT_EQ(samples, 10000u);
  EXPECT_EQ(polled_at, (std::vector<std::uint64_t>{0, kPollSamples, 2 * kPollSamples}));
  EXPECT_EQ(r.figures.samples, 10000u);
}

TEST(RunController, APollThatThrowsStopsTheRunThere) {
  const Scenario sc = load_scenario_string(busy_scenario(10.0), "busy");
  std::uint64_t samples = 0, polls = 0;
  EXPECT_THROW((void)run_controller<double>(sc, 0, [&samples](const SignalValues&) { ++samples; },
                                            [&polls] {
                                              if (++polls == 2) throw std::runtime_error("interrupted");
                                            }),
               std::runtime_error);
  EXPECT_EQ(samples, kPollSamples);
}

TEST(ReferenceTable, OnlyWhenThereIsSomethingToShareAndWithinTheBound) {
  const Scenario two = load_scenario_string(busy_scenario(2.0), "two");
  EXPECT_EQ(reference_table<double>(two).size(), 2000u);
  EXPECT_EQ(reference_table<float>(two).size(), 2000u);

  std::string one_text = busy_scenario(2.0);
  one_text.erase(one_text.rfind("[[controller]]"));
  const Scenario one = load_scenario_string(one_text, "one");
  ASSERT_EQ(one.controllers.size(), 1u);
  EXPECT_TRUE(reference_table<double>(one).empty());

  const Scenario longer = load_scenario_string(busy_scenario(double(kMaxTabulatedSamples + 1) * 1e-3), "long");
  EXPECT_TRUE(reference_table<double>(longer).empty());
}

template <typename Scalar>
void expect_same_runs_with_and_without_the_table() {
  const Scenario sc = load_scenario_string(busy_scenario(2.0), "busy");
  const std::vector<ReferenceSample<Scalar>> table = reference_table<Scalar>(sc);
  ASSERT_FALSE(table.empty());
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    SCOPED_TRACE(sc.controllers[n].name);
    const ControllerResult alone = run_controller<Scalar>(sc, n, true);
    const ControllerResult shared = run_controller<Scalar>(sc, n, true, {}, table);
    EXPECT_GT(alone.figures.fault_count, 0u);
    for (std::size_t j = 0; j < kSignalNames.size(); ++j) {
      const auto& a = alone.trace.columns[j];
      const auto& b = shared.trace.columns[j];
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k)
        ASSERT_TRUE(a[k] == b[k] || (std::isnan(a[k]) && std::isnan(b[k]))) << kSignalNames[j] << " k = " << k;
    }
    EXPECT_EQ(alone.figures.rms_error_deg, shared.figures.rms_error_deg);
    EXPECT_EQ(alone.figures.energy_paper_j, shared.figures.energy_paper_j);
  }
}
TEST(ReferenceTable, RunsAreTheSameWithAndWithoutItDouble) { expect_same_runs_with_and_without_the_table<double>(); }
TEST(ReferenceTable, RunsAreTheSameWithAndWithoutItFloat) { expect_same_runs_with_and_without_the_table<float>(); }

// A run without a series or moves steps in a loop of its own (simulation.cpp):
// every figure equals that of the run recorded, on the busy scenario, on a
// stick-slip plant (events inside samples) and on a move (the recorded side
// also feeds the move figures).
TEST(RunController, FiguresAreTheSameRecordedOrNot) {
  std::string stick_slip = busy_scenario(1.0);
  stick_slip.replace(stick_slip.find("[plant]\n"), 8, "[plant]\ncoulomb_friction_nm = 0.004\nstatic_friction_nm = 0.006\n");
  const std::string move = R"(duration_s = 1.0
[plant]
coulomb_friction_nm = 0.002
[reference]
type = "move"
max_velocity_rad_per_s = 20.0
max_acceleration_rad_per_s2 = 400.0
[[reference.waypoint]]
angle_rad = 1.0
dwell_s = 0.3
[[reference.waypoint]]
angle_rad = -0.5
[[controller]]
type = "smc-adaptive"
[[controller]]
type = "pid"
)";
  for (const std::string& text : {busy_scenario(1.0), stick_slip, move}) {
    const Scenario sc = load_scenario_string(text, "case");
    for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
      SCOPED_TRACE(sc.controllers[n].name);
      const ControllerResult recorded = run_controller<double>(sc, n, true);
      const ControllerResult quiet = run_controller<double>(sc, n, false);
      EXPECT_GT(recorded.trace.columns[0].size(), 0u);
      EXPECT_EQ(figures_json(quiet.figures).dump(), figures_json(recorded.figures).dump());
      EXPECT_EQ(quiet.diverged_at_s, recorded.diverged_at_s);
    }
  }
}

// A table of another reference, sample time or duration is not used: the run
// evaluates its own reference instead of reading wrong values.
TEST(ReferenceTable, ATableThatDoesNotFitTheLoopIsNotUsed) {
  const Scenario sc = load_scenario_string(busy_scenario(2.0), "busy");
  const LoopSettings<double> settings = sc.loop_settings();
  auto loop = [&] {
    return ClosedLoop<double>(settings, IdealSensor<double>(), convert_reference<double>(sc.reference),
                              PidController<double>());
  };
  const std::vector<ReferenceSample<double>> right = reference_table<double>(sc);
  std::vector<ReferenceSample<double>> shorter(right.begin(), right.end() - 1);
  std::vector<ReferenceSample<double>> other(right.size());
  tabulate(paper_ramp<double>(), settings.sample_time_s, std::span<ReferenceSample<double>>(other));
  std::vector<ReferenceSample<double>> slower(right.size());
  tabulate(convert_reference<double>(sc.reference), 2 * settings.sample_time_s,
           std::span<ReferenceSample<double>>(slower));
  EXPECT_TRUE(loop().use_reference_table(right));
  EXPECT_TRUE(loop().use_reference_table({}));
  EXPECT_FALSE(loop().use_reference_table(shorter));
  EXPECT_FALSE(loop().use_reference_table(other));
  EXPECT_FALSE(loop().use_reference_table(slower));
  ClosedLoop<double> refused = loop(), plain = loop();
  (void)refused.use_reference_table(other);
  EXPECT_EQ(refused.run().rms_error_deg, plain.run().rms_error_deg);
}

}  // namespace
}  // namespace dcservo::io
