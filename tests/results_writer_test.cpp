// Tests of src/results_writer.cpp: what summary.json says of each controller.
#include "dcservo/io/results_writer.hpp"

#include <gtest/gtest.h>

#include "dcservo/io/scenario.hpp"
#include "dcservo/io/simulation.hpp"

namespace {

constexpr const char* kScenario = R"(
name = "counters"
duration_s = 2.0
[reference]
type = "sine"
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

// A robust SMC reports what its estimator did with the samples; the counts add
// up to the samples it was given (every sample is updated, or skipped for one
// reason), and the paper method and PID have no such entry.
TEST(ResultsWriter, RobustEstimatorCountersAccountForEverySample) {
  const auto result = dcservo::io::run_scenario(dcservo::io::load_scenario_string(kScenario, "counters.toml"), false);
  const auto summary = dcservo::io::summary_json(result);
  const auto& controllers = summary.at("controllers");
  ASSERT_EQ(controllers.size(), 3u);
  const auto& robust = controllers[0];
  ASSERT_TRUE(robust.contains("robust_estimator"));
  const auto& c = robust.at("robust_estimator");
  const std::uint64_t samples = robust.at("samples").get<std::uint64_t>();
  const auto n = [&](const char* key) { return c.at(key).get<std::uint64_t>(); };
  EXPECT_GT(n("updates"), samples / 2);
  // the first sample starts the filters and is not counted; every other one is an
  // update or skipped for exactly one reason (clipped samples are still updates)
  EXPECT_EQ(n("updates") + n("unexcited") + n("settling") + n("rejected") + n("load_guarded") + 1, samples);
  EXPECT_EQ(n("change_restarts"), 0u);
  EXPECT_FALSE(controllers[1].contains("robust_estimator"));
  EXPECT_FALSE(controllers[2].contains("robust_estimator"));
}

}  // namespace
