// Tests of src/run/results_writer.cpp: what summary.json says of each controller.
#include "dcservo/run/results_writer.hpp"

#include <gtest/gtest.h>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

constexpr const char* kScenario = R"(
name = "counters"
duration_s = 2.0
[reference]
type = "sine"
[[sensor.fault]]
at_s = 1.0
duration_s = 0.01
kind = "nan"
signal = "angle"
[[controller]]
type = "smc-adaptive"
name = "robust"
[controller.estimator]
method = "robust"
[[controller]]
type = "smc-adaptive"
name = "paper"
[[controller]]
type = "pid"
)";

// A robust SMC reports what its estimator did with the samples: every counter
// of the run, under its key; the counts add up to the samples it was given
// (every sample is updated, or skipped for one reason, or restarts the filters
// after a fault), and the paper method and PID have no such entry.
TEST(ResultsWriter, RobustEstimatorCountersAccountForEverySample) {
  const auto result = dcservo::io::run_scenario(dcservo::io::load_scenario_string(kScenario, "counters.toml"), false);
  ASSERT_TRUE(result.controllers[0].robust_estimator_counters.has_value());
  const auto& counters = *result.controllers[0].robust_estimator_counters;
  const auto summary = dcservo::io::summary_json(result);
  const auto& controllers = summary.at("controllers");
  ASSERT_EQ(controllers.size(), 3u);
  const auto& robust = controllers[0];
  ASSERT_TRUE(robust.contains("robust_estimator"));
  const auto& c = robust.at("robust_estimator");
  const std::uint64_t samples = robust.at("samples").get<std::uint64_t>();
  const auto n = [&](const char* key) { return c.at(key).get<std::uint64_t>(); };
  EXPECT_EQ(c.size(), 10u);
  EXPECT_EQ(n("updates"), counters.updates);
  EXPECT_EQ(n("unexcited"), counters.unexcited);
  EXPECT_EQ(n("settling"), counters.settling);
  EXPECT_EQ(n("rejected"), counters.rejected);
  EXPECT_EQ(n("clipped"), counters.clipped);
  EXPECT_EQ(n("filter_restarts"), counters.filter_restarts);
  EXPECT_EQ(n("information_resets"), counters.information_resets);
  EXPECT_EQ(n("load_guarded"), counters.load_guarded);
  EXPECT_EQ(n("change_restarts"), counters.change_restarts);
  EXPECT_EQ(n("load_steps"), counters.load_steps);
  EXPECT_GT(n("updates"), samples / 2);
  EXPECT_GE(n("rejected"), 1u);         // the NaN samples (held by the measurement guard)
  EXPECT_GE(n("filter_restarts"), 1u);  // and the restart after them
  // the first sample starts the filters and is not counted; every other one is an
  // update, skipped for exactly one reason (clipped samples are still updates), or
  // the first good sample after a fault, which restarts the filters
  EXPECT_EQ(n("updates") + n("unexcited") + n("settling") + n("rejected") + n("load_guarded") +
                n("filter_restarts") + 1,
            samples);
  EXPECT_FALSE(controllers[1].contains("robust_estimator"));
  EXPECT_FALSE(controllers[2].contains("robust_estimator"));
}

}  // namespace
