// robust/sample_time.hpp: tunables in seconds become sample counts and
// running-mean weights that scale with Ts; the defaults give the whole
// numbers of samples the estimator was designed with at Ts = 1 ms.
#include <gtest/gtest.h>

#include "dcservo/robust/sample_time.hpp"
#include "dcservo/robust_estimator.hpp"

using dcservo::robust::memory_weight;
using dcservo::robust::samples_in;

TEST(SampleTime, SamplesScaleWithTheSampleTime) {
  for (double ts : {1e-4, 1e-3, 2e-3, 1e-2}) {
    EXPECT_EQ(samples_in(0.3, ts), int(0.3 / ts + 0.5)) << ts;
    EXPECT_NEAR(samples_in(0.3, ts) * ts, 0.3, ts / 2) << ts;  // the same time, to half a sample
  }
  EXPECT_EQ(samples_in(0.0, 1e-3), 0);
  EXPECT_EQ(samples_in(-1.0, 1e-3), 0);
  EXPECT_EQ(samples_in(1e9, 1e-3), 1000000);
  EXPECT_EQ(samples_in(float(0.3), float(1e-3)), 300);
}

TEST(SampleTime, WeightIsTheSampleTimeOverTheTimeConstant) {
  EXPECT_DOUBLE_EQ(memory_weight(0.5, 1e-3), 0.002);
  EXPECT_DOUBLE_EQ(memory_weight(0.05, 2e-3), 0.04);
  EXPECT_EQ(memory_weight(1e-4, 1e-3), 1.0);  // at most 1
  // a running mean with the weight Ts/τ has the time constant τ whatever Ts is
  for (double ts : {1e-4, 1e-3}) {
    double m = 0.0;
    for (int k = 0; k < int(0.5 / ts + 0.5); ++k) m += memory_weight(0.5, ts) * (1.0 - m);
    EXPECT_NEAR(m, 1.0 - std::exp(-1.0), 2e-3) << ts;
  }
}

TEST(SampleTime, DefaultsAtOneMillisecond) {
  const dcservo::RobustEstimatorParameters<double> p;
  EXPECT_EQ(samples_in(p.change_holdoff_s, 1e-3), 300);
  EXPECT_EQ(samples_in(p.max_glitch_run_s, 1e-3), 3);
  EXPECT_EQ(memory_weight(p.change_memory_s, 1e-3), 0.02);
}
