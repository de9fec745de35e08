// Self-tuning rule (paper Table 1, Eqs. 31–32).
#include "dcservo/self_tuning.hpp"
#include "dcservo/sliding_mode.hpp"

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

// reaching = "aware" (docs/model.md §6): ρ_R starts at 2|σ₀|/T_r at the
// first sample of a segment, decays linearly to 0 over T_r (so its integral is
// |σ₀|), is 0 once σ changes sign, and restarts when the segment index changes.
TEST(ReachingTerm, IntegralIsInitialSigmaAndStopsAtTheCrossing) {
  dcservo::ReachingTerm<double> r;
  const double ts = 1e-3, tr = 0.1, sigma0 = 20.0;
  double integral = 0.0;
  double first = r.update(1, sigma0, ts, tr);
  EXPECT_DOUBLE_EQ(first, 2 * sigma0 / tr);
  integral += first * ts;
  for (int k = 1; k < 200; ++k) {
    const double rho = r.update(1, sigma0, ts, tr);  // σ never crosses: the term runs out at T_r
    EXPECT_GE(rho, 0.0);
    integral += rho * ts;
  }
  // Left Riemann sum of the linear decay: |σ₀| + ρ_R0·Ts/2.
  EXPECT_NEAR(integral, sigma0, 2 * sigma0 / tr * ts);
  EXPECT_EQ(r.update(1, sigma0, ts, tr), 0.0);
  // A new segment restarts it; a crossing ends it.
  EXPECT_DOUBLE_EQ(r.update(2, -5.0, ts, tr), 2 * 5.0 / tr);
  EXPECT_GT(r.update(2, -4.0, ts, tr), 0.0);
  EXPECT_EQ(r.update(2, 0.5, ts, tr), 0.0);
  EXPECT_EQ(r.update(2, -4.0, ts, tr), 0.0);  // stays off for the rest of the segment
  EXPECT_EQ(r.update(3, 0.0, ts, tr), 0.0);   // starting on the surface: nothing to reach
}

TEST(ReachingTerm, AwareNeverBelowPaperAndPaperUnchanged) {
  using dcservo::SlidingModeController;
  using dcservo::SlidingModeParameters;
  SlidingModeParameters<double> paper, aware;
  aware.self_tuning.reaching = dcservo::ReachingMode::aware;
  SlidingModeController<double> cp(paper), ca(aware);
  dcservo::ControlInput<double> in{};
  in.sample_time_s = 1e-3;
  for (int k = 0; k < 300; ++k) {
    in.reference.angle_rad = 1.0;
    in.reference.segment = k < 150 ? 1u : 2u;
    in.measurement.angle_rad = 0.002 * k;
    (void)cp.update(in);
    (void)ca.update(in);
    EXPECT_GE(ca.signals().rho, cp.signals().rho) << k;
    if (k == 0 || k == 150) {
      EXPECT_GT(ca.signals().rho, cp.signals().rho) << k;
    }
  }
}

}  // namespace
