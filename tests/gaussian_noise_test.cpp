// Tests of dcservo/gaussian_noise.hpp: N(0, 1) moments of many samples, the
// uniform range, and seeded reproducibility.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dcservo/gaussian_noise.hpp"

namespace dcservo {
namespace {

TEST(GaussianNoise, MomentsOfManySamples) {
  GaussianNoise noise(12345);
  const int n = 400000;
  double sum = 0, sum2 = 0, sum3 = 0, sum4 = 0;
  int within_one = 0;
  for (int k = 0; k < n; ++k) {
    const double x = noise.normal();
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    sum3 += x * x * x;
    sum4 += x * x * x * x;
    within_one += std::abs(x) < 1.0;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Bounds of about 5 standard errors: mean ± 5/√n, variance ± 5·√(2/n).
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum3 / n, 0.0, 5.0 * std::sqrt(15.0 / n));  // skewness 0
  EXPECT_NEAR(sum4 / n, 3.0, 5.0 * std::sqrt(96.0 / n));  // kurtosis 3
  EXPECT_NEAR(double(within_one) / n, 0.682689, 5.0 * std::sqrt(0.2166 / n));
}

TEST(GaussianNoise, UniformIsInHalfOpenUnitInterval) {
  GaussianNoise noise(7);
  double sum = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double u = noise.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(GaussianNoise, SeededAndReproducible) {
  GaussianNoise a(42), b(42), c(43);
  std::vector<double> first;
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    const double x = a.normal();
    first.push_back(x);
    EXPECT_EQ(x, b.normal());
    differs = differs || (x != c.normal());
  }
  EXPECT_TRUE(differs);
  a.reset(42);
  for (int k = 0; k < 1000; ++k) EXPECT_EQ(a.normal(), first[k]);
}

TEST(GaussianNoise, ConsecutiveSamplesAreUncorrelated) {
  GaussianNoise noise(99);
  const int n = 200000;
  double previous = noise.normal(), sum = 0;
  for (int k = 0; k < n; ++k) {
    const double x = noise.normal();
    sum += x * previous;  // includes the Box–Muller pairs (cos, sin of one draw)
    previous = x;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
}

}  // namespace
}  // namespace dcservo
