// Self-tuning rule (paper Table 1, Eqs. 31–32).
#include "dcservo/self_tuning.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct Case {
  double acceleration, a_hat, velocity, r, alpha, rho_min, expected_rho;
};

TEST(SelfTuning, TableDrivenCases) {
  const Case cases[] = {
      // D = ω̇_d + Â ω; ρ = (1+r)|D| + α/2 if above ρ_min
      {0.0, 45.0, 2.0, 0.5, 20.0, 20.0, 1.5 * 90.0 + 10.0},     // 145
      {-100.0, 10.0, 1.0, 0.5, 20.0, 20.0, 1.5 * 90.0 + 10.0},  // |D| = 90
      {0.0, 45.0, 0.0, 0.5, 20.0, 20.0, 20.0},                  // D = 0: α/2 = 10 < ρ_min
      {5.0, 0.0, 0.0, 0.5, 20.0, 20.0, 20.0},                   // 17.5 < 20
      {8.0, 0.0, 0.0, 0.5, 20.0, 20.0, 22.0},                   // 12 + 10 = 22 > 20
      {0.0, 45.0, -3.0, 0.0, 0.0, 0.0, 135.0},                  // r = α = ρ_min = 0
      {1.0, 2.0, 3.0, 0.9, 4.0, 100.0, 100.0},                  // 15.3 < 100
  };
  for (const auto& c : cases) {
    const dcservo::SelfTuningParameters<double> p{c.r, c.alpha, c.rho_min};
    const double d = dcservo::disturbance_estimate(c.acceleration, c.a_hat, c.velocity);
    EXPECT_DOUBLE_EQ(dcservo::self_tuned_rho(p, d), c.expected_rho) << "D = " << d;
  }
}

TEST(SelfTuning, NonFiniteDisturbanceFallsBackToRhoMin) {
  const dcservo::SelfTuningParameters<float> p{0.5f, 20.0f, 20.0f};
  EXPECT_EQ(dcservo::self_tuned_rho(p, std::nanf("")), 20.0f);
}

TEST(SelfTuning, MonotoneInDisturbanceMagnitude) {
  const dcservo::SelfTuningParameters<double> p{};
  double previous = 0.0;
  for (double d = 0.0; d < 1000.0; d += 7.5) {
    const double rho = dcservo::self_tuned_rho(p, d);
    EXPECT_GE(rho, previous);
    EXPECT_GE(rho, p.rho_min);
    EXPECT_DOUBLE_EQ(rho, dcservo::self_tuned_rho(p, -d));
    previous = rho;
  }
}

}  // namespace
