// RLS with multiple forgetting factors (paper Eqs. 5–15, docs/model.md §5).
#include "dcservo/rls_multi_forgetting.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace {

using dcservo::RlsMultiForgetting;
using dcservo::RlsParameters;

// Discrete model the regression is exact for: ω(k) = ω(k−1) + Ts(−A ω(k−1) + B v(k−1)).
struct DiscreteMotor {
  double a, b, ts, omega = 0.0;
  double step(double v) { return omega += ts * (-a * omega + b * v); }
};

template <typename Scalar>
class RlsTyped : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(RlsTyped, Scalars);

TYPED_TEST(RlsTyped, ConvergesWithinOnePercentUnderPersistentExcitation) {
  using S = TypeParam;
  RlsMultiForgetting<S> rls{RlsParameters<S>{}};
  DiscreteMotor motor{45.13, 1074.6, 1e-3};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> volts(-2.0, 2.0);
  double v_prev = 0.0;
  (void)rls.update(S(motor.omega), S(0), S(1e-3));
  for (int k = 0; k < 20000; ++k) {
    const double omega = motor.step(v_prev);
    (void)rls.update(S(omega), S(v_prev), S(1e-3));
    v_prev = volts(rng);
  }
  const auto est = rls.estimate();
  EXPECT_NEAR(double(est.a_hat_per_s), 45.13, 0.01 * 45.13);
  EXPECT_NEAR(double(est.b_hat), 1074.6, 0.01 * 1074.6);
}

TEST(Rls, ReconvergesAfterAStepInInertia) {
  RlsMultiForgetting<double> rls{RlsParameters<double>{}};
  DiscreteMotor motor{45.13, 1074.6, 1e-3};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> volts(-2.0, 2.0);
  double v_prev = 0.0;
  (void)rls.update(0.0, 0.0, 1e-3);
  auto run = [&](int n) {
    for (int k = 0; k < n; ++k) {
      (void)rls.update(motor.step(v_prev), v_prev, 1e-3);
      v_prev = volts(rng);
    }
  };
  run(10000);
  ASSERT_NEAR(rls.estimate().b_hat, 1074.6, 0.01 * 1074.6);
  motor.a = 10.02;  // disk added: J grows, A and B drop
  motor.b = 238.6;
  run(500);
  EXPECT_GT(std::abs(rls.estimate().b_hat - 238.6), 0.05 * 238.6) << "the change must be visible before re-convergence";
  run(1500);  // λ = 0.995: memory ~ 200 samples; the coupled update needs ~1.5 s here

  EXPECT_NEAR(rls.estimate().a_hat_per_s, 10.02, 0.01 * 10.02);
  EXPECT_NEAR(rls.estimate().b_hat, 238.6, 0.01 * 238.6);
}

TEST(Rls, CovarianceStaysBoundedWithoutExcitation) {
  RlsParameters<double> p;
  RlsMultiForgetting<double> rls{p};
  for (int k = 0; k < 1000000; ++k) (void)rls.update(0.0, 0.0, 1e-3);
  for (int n = 0; n < 2; ++n) {
    EXPECT_TRUE(std::isfinite(rls.covariance()[n]));
    EXPECT_LE(rls.covariance()[n], p.covariance_max[n]);
    EXPECT_GT(rls.covariance()[n], 0.0);
  }
  EXPECT_DOUBLE_EQ(rls.estimate().a_hat_per_s, p.initial_estimate[0]);
  // Without the bound, P would have grown by 1/λ per sample: the guard is what holds it.
  EXPECT_EQ(rls.covariance()[0], p.covariance_max[0]);
}

TEST(Rls, DeterminantOfCoupledSystemStaysPositiveOnRandomInputs) {
  RlsMultiForgetting<double> rls{RlsParameters<double>{}};
  std::mt19937 rng(123);
  std::uniform_real_distribution<double> big(-1e3, 1e3);
  for (int k = 0; k < 100000; ++k) {
    const std::array<double, 2> phi{big(rng) * 1e-3, big(rng) * 1e-2};
    (void)rls.update_regression(phi, big(rng) * 1e-2);
    ASSERT_GT(rls.last_determinant(), 0.0) << "k = " << k;
    ASSERT_TRUE(std::isfinite(rls.estimate().a_hat_per_s) && std::isfinite(rls.estimate().b_hat));
    ASSERT_GT(rls.covariance()[0], 0.0);
    ASSERT_GT(rls.covariance()[1], 0.0);
  }
}

TEST(Rls, EquationFourteenByHand) {
  // One update from known P, θ̂, φ, y against the closed-form solution of Eq. 14.
  RlsParameters<double> p;
  p.forgetting = {0.9, 0.8};
  p.initial_estimate = {2.0, 50.0};
  p.initial_covariance = {10.0, 1000.0};
  p.covariance_max = {1e6, 1e6};
  RlsMultiForgetting<double> rls{p};
  const std::array<double, 2> phi{-0.3, 0.02};
  const double y = 0.7;
  ASSERT_TRUE(rls.update_regression(phi, y));
  const double l1 = 10.0 * -0.3 / (0.9 + 0.09 * 10.0), l2 = 1000.0 * 0.02 / (0.8 + 0.0004 * 1000.0);
  const double r1 = 2.0 + l1 * (y - phi[0] * 2.0), r2 = 50.0 + l2 * (y - phi[1] * 50.0);
  const double det = 1.0 - l1 * phi[1] * l2 * phi[0];
  EXPECT_NEAR(rls.estimate().a_hat_per_s, (r1 - l1 * phi[1] * r2) / det, 1e-12);
  EXPECT_NEAR(rls.estimate().b_hat, (r2 - l2 * phi[0] * r1) / det, 1e-12);
  EXPECT_NEAR(rls.covariance()[0], (1 - l1 * phi[0]) * 10.0 / 0.9, 1e-12);
  EXPECT_NEAR(rls.covariance()[1], (1 - l2 * phi[1]) * 1000.0 / 0.8, 1e-9);
}

TEST(Rls, CommonDenominatorsKeepPrecisionWhereTheGainsNearOne) {
  // φ_i² P_i from 10³ to 10⁵: L_iφ_i is within 10⁻³–10⁻⁵ of 1, where the
  // paper's form, 1 − L_iφ_i and 1 − (L₁φ₂)(L₂φ₁), cancels. Reference: Eqs. 12–14
  // as written, in long double (whose own error here is about 10⁻¹⁴).
  if (std::numeric_limits<long double>::digits < 64) GTEST_SKIP() << "long double is not wider than double here";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_theta = 0.0, worst_covariance = 0.0;
  for (int n = 0; n < 1000; ++n) {
    RlsParameters<double> p;
    p.forgetting = {0.99 + 0.01 * u(rng), 0.99 + 0.01 * u(rng)};
    const std::array<double, 2> phi{-0.05 - 0.1 * u(rng), 0.001 + 0.004 * u(rng)};
    const double phi1_sq_p1 = std::pow(10.0, 3.0 + 2.0 * u(rng)), phi2_sq_p2 = std::pow(10.0, 3.0 + 2.0 * u(rng));
    p.initial_covariance = {phi1_sq_p1 / (phi[0] * phi[0]), phi2_sq_p2 / (phi[1] * phi[1])};
    p.covariance_max = {1e300, 1e300};
    p.initial_estimate = {10.0 + 40.0 * u(rng), 200.0 + 900.0 * u(rng)};
    const double y = u(rng) - 0.5;
    RlsMultiForgetting<double> rls{p};
    ASSERT_TRUE(rls.update_regression(phi, y)) << "case " << n;
    using Long = long double;
    const Long p1 = p.initial_covariance[0], p2 = p.initial_covariance[1];
    const Long l1 = p.forgetting[0], l2 = p.forgetting[1], f1 = phi[0], f2 = phi[1];
    const Long th1 = p.initial_estimate[0], th2 = p.initial_estimate[1];
    const Long k1 = p1 * f1 / (l1 + f1 * f1 * p1), k2 = p2 * f2 / (l2 + f2 * f2 * p2);
    const Long r1 = th1 + k1 * (Long(y) - f1 * th1), r2 = th2 + k2 * (Long(y) - f2 * th2);
    const Long det = 1 - k1 * f2 * k2 * f1;
    const Long t1 = (r1 - k1 * f2 * r2) / det, t2 = (r2 - k2 * f1 * r1) / det;
    const Long q1 = (1 - k1 * f1) * p1 / l1, q2 = (1 - k2 * f2) * p2 / l2;
    auto relative = [](double got, Long want) { return double(std::fabs(Long(got) - want) / std::fabs(want)); };
    worst_theta = std::max({worst_theta, relative(rls.estimate().a_hat_per_s, t1), relative(rls.estimate().b_hat, t2)});
    worst_covariance =
        std::max({worst_covariance, relative(rls.covariance()[0], q1), relative(rls.covariance()[1], q2)});
  }
  // The paper's form in double reaches 2·10⁻¹¹ on both here.
  EXPECT_LT(worst_theta, 1e-13);
  EXPECT_LT(worst_covariance, 1e-13);
}

TEST(Rls, AParameterWithoutExcitationKeepsItsEstimateBitForBit) {
  // φ_i = 0 gives no information on θ̂_i: Eq. 14 leaves it as it is, whatever λ.
  RlsParameters<double> p;
  p.forgetting = {0.99, 0.97};
  p.initial_estimate = {12.5, 345.0};
  RlsMultiForgetting<double> rest{p}, stalled{p};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> volts(-5.0, 5.0);
  for (int k = 0; k < 100000; ++k) {
    (void)rest.update_regression({0.0, 0.0}, 0.0);
    (void)stalled.update_regression({0.0, volts(rng) * 1e-3}, volts(rng) * 1e-2);  // ω_m = 0, v varies
  }
  EXPECT_EQ(rest.estimate().a_hat_per_s, 12.5);
  EXPECT_EQ(rest.estimate().b_hat, 345.0);
  EXPECT_EQ(stalled.estimate().a_hat_per_s, 12.5);
  EXPECT_NE(stalled.estimate().b_hat, 345.0);
}

TEST(Rls, ANearlySingularUpdateIsSkippedAndALargeCovarianceIsNot) {
  // φ_i² P_i = 10⁷ for both: determinant ≈ 2·10⁻⁷ < kMinDeterminant.
  RlsParameters<double> p;
  p.forgetting = {1.0, 1.0};
  const std::array<double, 2> phi{-0.1, 0.005};
  p.initial_covariance = {1e7 / (phi[0] * phi[0]), 1e7 / (phi[1] * phi[1])};
  p.covariance_max = {1e12, 1e12};
  RlsMultiForgetting<double> singular{p};
  EXPECT_FALSE(singular.update_regression(phi, 0.3));
  EXPECT_NEAR(singular.last_determinant(), 2e-7, 1e-12);
  EXPECT_EQ(singular.skipped_updates(), 1u);
  EXPECT_EQ(singular.estimate().a_hat_per_s, p.initial_estimate[0]);
  // d₁d₂ overflows double, the determinant (≈ 1/11) does not: the update runs.
  p.initial_covariance = {1e304, 1e3};
  p.covariance_max = {1e306, 1e306};
  RlsMultiForgetting<double> large{p};
  ASSERT_TRUE(large.update_regression({100.0, 0.1}, 0.5));
  EXPECT_NEAR(large.last_determinant(), 1.0 / 11.0, 1e-12);
  EXPECT_TRUE(std::isfinite(large.estimate().a_hat_per_s) && std::isfinite(large.estimate().b_hat));
  EXPECT_GT(large.covariance()[0], 0.0);
}

TEST(Rls, NonFiniteInputsSkipTheUpdate) {
  RlsMultiForgetting<double> rls{RlsParameters<double>{}};
  (void)rls.update(1.0, 0.5, 1e-3);
  (void)rls.update(1.1, 0.5, 1e-3);
  const auto before = rls.estimate();
  EXPECT_FALSE(rls.update(std::nan(""), 0.5, 1e-3));
  EXPECT_FALSE(rls.update(1.2, INFINITY, 1e-3));
  EXPECT_EQ(rls.estimate().a_hat_per_s, before.a_hat_per_s);
  EXPECT_EQ(rls.estimate().b_hat, before.b_hat);
  EXPECT_EQ(rls.skipped_updates(), 2u);
}

}  // namespace
