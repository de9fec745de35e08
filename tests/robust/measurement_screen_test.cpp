// MeasurementScreen (robust/measurement_screen.hpp): unusable, held, glitch and
// glitch-run samples on a ramp whose next angle is known exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/robust/measurement_screen.hpp"

using dcservo::Measurement;
using dcservo::robust::MeasurementScreen;
using dcservo::robust::SampleVerdict;

TEST(MeasurementScreen, UnusableSamples) {
  using S = MeasurementScreen<double>;
  EXPECT_TRUE(S::usable({0.1, 1.0}, 0.5, 1e-3));
  EXPECT_FALSE(S::usable({NAN, 1.0}, 0.5, 1e-3));
  EXPECT_FALSE(S::usable({0.1, INFINITY}, 0.5, 1e-3));
  EXPECT_FALSE(S::usable({0.1, 1.0}, NAN, 1e-3));
  EXPECT_FALSE(S::usable({0.1, 1.0}, 0.5, 0.0));
  EXPECT_FALSE(S::usable({0.1, 1.0}, 0.5, -1e-3));
  EXPECT_FALSE(S::usable({0.1, 1.0}, 0.5, INFINITY));
}

TEST(MeasurementScreen, HeldSampleWhileTurning) {
  MeasurementScreen<double> s(0.05);
  s.restart(0.0, 1.0);
  EXPECT_EQ(s.check(0.0, 1.0, 3), SampleVerdict::held);  // bit-identical, ω ≠ 0
  EXPECT_EQ(s.check(0.0, 0.0, 3), SampleVerdict::good);  // at rest the same angle is expected
  EXPECT_EQ(s.check(1e-3, 1.0, 3), SampleVerdict::good);
}

TEST(MeasurementScreen, GlitchIsJudgedAgainstTheLinearPrediction) {
  MeasurementScreen<double> s(0.05);
  const double w = 2.0, ts = 1e-3;
  s.restart(0.0, w);
  // the first sample after a restart has no prediction yet: even a jump is good
  EXPECT_EQ(s.check(1.0, w, 3), SampleVerdict::good);
  s.restart(0.0, w);
  for (int k = 1; k <= 5; ++k) {
    ASSERT_EQ(s.check(w * ts * k, w, 3), SampleVerdict::good) << k;
    s.accept(w * ts * k, w);
  }
  EXPECT_DOUBLE_EQ(s.prediction(), w * ts * 6);
  EXPECT_EQ(s.check(w * ts * 6 + 0.049, w, 3), SampleVerdict::good);  // inside the threshold
  EXPECT_EQ(s.check(w * ts * 6 + 0.051, w, 3), SampleVerdict::glitch);
  s.accept_prediction();  // the filters ran on the prediction, which is now θ(k−1)
  EXPECT_DOUBLE_EQ(s.last_angle(), w * ts * 6);
  EXPECT_DOUBLE_EQ(s.prediction(), w * ts * 7);
}

TEST(MeasurementScreen, AGlitchRunLongerThanTheMaximumIsARealJump) {
  for (int max_run : {0, 1, 3}) {
    MeasurementScreen<double> s(0.05);
    s.restart(0.0, 0.0);
    s.accept(0.0, 0.0);
    for (int n = 1; n <= max_run; ++n) {
      ASSERT_EQ(s.check(1.0, 0.0, max_run), SampleVerdict::glitch) << n;
      s.accept_prediction();
    }
    EXPECT_EQ(s.check(1.0, 0.0, max_run), SampleVerdict::glitch_run) << max_run;
  }
  // a good sample ends the run
  MeasurementScreen<double> s(0.05);
  s.restart(0.0, 0.0);
  s.accept(0.0, 0.0);
  EXPECT_EQ(s.check(1.0, 0.0, 1), SampleVerdict::glitch);
  s.accept_prediction();
  s.accept(0.0, 0.0);
  EXPECT_EQ(s.check(1.0, 0.0, 1), SampleVerdict::glitch);
}
