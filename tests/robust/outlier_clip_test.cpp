// OutlierClip (robust/outlier_clip.hpp): the first error sets the scale, an
// outlier is clipped to exactly ±κ s, and on Gaussian errors the scale is
// their standard deviation (clipping at 4σ removes 6·10⁻⁵ of the samples).
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/gaussian_noise.hpp"
#include "dcservo/robust/outlier_clip.hpp"

using dcservo::robust::OutlierClip;

TEST(OutlierClip, FirstErrorStartsTheScale) {
  OutlierClip<double> c(4.0);
  double e = 3.0;
  EXPECT_FALSE(c.clip(e));
  EXPECT_EQ(c.scale(), 4.0);  // |ε| + 1
  EXPECT_EQ(c.normalised_square(e), 9.0 / 16.0);
  c.restart();
  double big = -100.0;
  EXPECT_FALSE(c.clip(big));  // a restart: the scale starts again at this error
  EXPECT_EQ(c.scale(), 101.0);
}

TEST(OutlierClip, OutlierIsClippedToTheBoundWithItsSign) {
  OutlierClip<double> c(4.0);
  double e = 1.0;
  c.clip(e);  // s = 2
  double up = 100.0, down = -100.0, inside = 7.9;
  EXPECT_TRUE(c.clip(up));
  EXPECT_EQ(up, 8.0);
  EXPECT_TRUE(c.clip(down));
  EXPECT_EQ(down, -8.0);
  EXPECT_FALSE(c.clip(inside));
  EXPECT_EQ(inside, 7.9);
}

TEST(OutlierClip, ScaleIsTheStandardDeviationOfGaussianErrors) {
  OutlierClip<double> c(4.0);
  dcservo::GaussianNoise rng(3);
  const double sigma = 0.7, w = 1e-3 / OutlierClip<double>::kScaleTimeConstantS;
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k < 200000; ++k) {
    double e = sigma * rng.normal();
    c.clip(e);
    c.learn(e, w);
    if (k > 20000) { sum += c.scale(); ++n; }
  }
  EXPECT_NEAR(sum / n, sigma, 0.02 * sigma);
}

TEST(OutlierClip, ScaleHasAFloor) {
  OutlierClip<double> c(4.0);
  double e = 0.0;
  c.clip(e);
  for (int k = 0; k < 100000; ++k) c.learn(0.0, 0.01);
  EXPECT_EQ(c.scale(), 1e-3);
}
