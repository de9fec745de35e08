// ChangeDetector and looks_like_load_step (robust/change_detector.hpp): the
// running mean crosses the threshold at the sample the closed form
// m_n = z − (z − 1)(1 − w)ⁿ gives; one outlier never fires; the holdoff counts
// the samples the detector sees.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/robust/change_detector.hpp"

using dcservo::robust::ChangeDetector;
using dcservo::robust::looks_like_load_step;

TEST(ChangeDetector, FitsNeverFire) {
  ChangeDetector<double> d(6.0);
  d.reset();
  for (int k = 0; k < 100000; ++k) ASSERT_FALSE(d.observe(1.0, 0.02, 300));
  EXPECT_NEAR(d.mean(), 1.0, 1e-12);
}

TEST(ChangeDetector, ASustainedRiseFiresWhenTheClosedFormSaysSo) {
  for (double w : {0.02, 0.005}) {
    const double z = 10.0, threshold = 6.0;
    // first n with z − (z − 1)(1 − w)ⁿ > threshold
    const int expected = int(std::ceil(std::log((z - threshold) / (z - 1.0)) / std::log(1.0 - w)));
    ChangeDetector<double> d(threshold);
    d.reset();
    int fired = -1;
    for (int n = 1; n <= 10000 && fired < 0; ++n)
      if (d.observe(z, w, 300)) fired = n;
    EXPECT_EQ(fired, expected) << w;
    EXPECT_EQ(d.mean(), 1.0);  // starts again after a detection
  }
}

TEST(ChangeDetector, OneOutlierDoesNotFire) {
  ChangeDetector<double> d(6.0);
  d.reset();
  EXPECT_FALSE(d.observe(16.0, 0.02, 300));  // a clipped outlier: z ≤ κ² = 16
  EXPECT_LT(d.mean(), 6.0);
}

TEST(ChangeDetector, HoldoffCountsTheSamplesSeen) {
  for (int holdoff : {0, 1, 50}) {
    ChangeDetector<double> d(6.0);
    d.reset();
    int first = -1, second = -1;
    for (int n = 1; n <= 5000 && second < 0; ++n) {
      if (d.observe(1e3, 0.5, holdoff)) (first < 0 ? first : second) = n;
    }
    ASSERT_GT(first, 0);
    // after the detection: `holdoff` samples without, then the first sample that crosses again
    ChangeDetector<double> fresh(6.0);
    fresh.reset();
    int cross = 0;
    while (!fresh.observe(1e3, 0.5, holdoff)) ++cross;  // samples before crossing from m = 1
    EXPECT_EQ(second - first, holdoff + cross + 1) << holdoff;
  }
}

TEST(ChangeDetector, LoadStepTest) {
  // |d̂ − d̄| against r(|Â ω_f| + |B̂ v_f|) = 0.1·(45·2 + 1000·0.5) = 59
  EXPECT_TRUE(looks_like_load_step(160.0, 100.0, 45.0, 2.0, 1000.0, 0.5, 0.1));
  EXPECT_FALSE(looks_like_load_step(158.0, 100.0, 45.0, 2.0, 1000.0, 0.5, 0.1));
  EXPECT_TRUE(looks_like_load_step(40.0, 100.0, 45.0, -2.0, 1000.0, -0.5, 0.1));  // signs do not matter
  EXPECT_FALSE(looks_like_load_step(100.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.1));
}
