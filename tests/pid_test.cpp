// Tests of dcservo/pid.hpp: Eq. 33 with the integral accumulated before use,
// anti-windup by conditional integration, reset, float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dcservo/pid.hpp"

namespace dcservo {
namespace {

template <typename Scalar>
class PidTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PidTest, Scalars);

template <typename S>
ControlInput<S> input(double theta_d, double omega_d, double theta_m, double omega_m, double ts = 1e-3,
                      double voltage_limit_v = 5.0) {
  ControlInput<S> in;
  in.voltage_limit_v = S(voltage_limit_v);
  in.reference.angle_rad = S(theta_d);
  in.reference.velocity_rad_per_s = S(omega_d);
  in.measurement.angle_rad = S(theta_m);
  in.measurement.velocity_rad_per_s = S(omega_m);
  in.sample_time_s = S(ts);
  return in;
}

TYPED_TEST(PidTest, PaperGainsByDefault) {
  const PidParameters<TypeParam> p;
  EXPECT_EQ(p.kp, TypeParam(5.5));
  EXPECT_EQ(p.ki, TypeParam(10));
  EXPECT_EQ(p.kd, TypeParam(0.25));
  EXPECT_FALSE(p.anti_windup);
}

// I(k) = I(k−1) + e₁(k) Ts is used in v(k) of the same sample: the first output
// already carries k_i e₁ Ts.
TYPED_TEST(PidTest, IntegralAccumulatedBeforeUse) {
  using S = TypeParam;
  PidController<S> pid;
  const S v = pid.update(input<S>(1.0, 0.0, 0.0, 0.0));
  EXPECT_NEAR(double(v), 5.5 + 10.0 * 1e-3, 1e-6);
  EXPECT_NEAR(double(pid.integral()), 1e-3, 1e-9);
  EXPECT_NEAR(double(pid.signals().e1_rad), 1.0, 0.0);
  EXPECT_TRUE(std::isnan(pid.signals().rho));  // not a PID signal
}

TYPED_TEST(PidTest, MatchesEquation33OnRandomErrors) {
  using S = TypeParam;
  PidParameters<S> p;
  p.kp = S(3.0);
  p.ki = S(-2.0);
  p.kd = S(0.7);
  PidController<S> pid(p);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double integral = 0.0;
  for (int k = 0; k < 500; ++k) {
    const double td = u(rng), wd = u(rng), tm = u(rng), wm = u(rng), ts = 1e-3 * (1.0 + 0.5 * u(rng));
    const double e1 = double(S(td)) - double(S(tm)), e2 = double(S(wd)) - double(S(wm));
    integral += e1 * double(S(ts));
    const double expected = 3.0 * e1 + 0.7 * e2 - 2.0 * integral;
    const S v = pid.update(input<S>(td, wd, tm, wm, ts));
    ASSERT_NEAR(double(v), expected, sizeof(S) == 8 ? 1e-12 : 1e-4) << "k = " << k;
    ASSERT_NEAR(double(pid.signals().e2_rad_per_s), e2, 1e-6);
  }
  pid.reset();
  EXPECT_EQ(pid.integral(), S(0));
  EXPECT_NEAR(double(pid.update(input<S>(0.5, 0.0, 0.0, 0.0))), 3.0 * 0.5 - 2.0 * 0.5e-3, 1e-6);
}

// A constant error with the output saturated: without anti-windup the integral grows
// without bound; with it, it freezes while the output is beyond the limit and driven further.
TYPED_TEST(PidTest, AntiWindupStopsIntegrationAtTheLimit) {
  using S = TypeParam;
  PidParameters<S> plain;
  PidParameters<S> guarded;
  guarded.anti_windup = true;
  PidController<S> a(plain), b(guarded);
  for (int k = 0; k < 2000; ++k) {  // 2 s at e₁ = 2 rad: k_p e₁ = 11 V > 5 V
    (void)a.update(input<S>(2.0, 0.0, 0.0, 0.0));
    (void)b.update(input<S>(2.0, 0.0, 0.0, 0.0));
  }
  EXPECT_NEAR(double(a.integral()), 4.0, 1e-3);
  EXPECT_EQ(b.integral(), S(0));  // saturated from the first sample: never integrates

  // Error below the limit: integrates normally until the output reaches the limit.
  PidController<S> c(guarded);
  double v = 0.0;
  for (int k = 0; k < 20000; ++k) v = double(c.update(input<S>(0.5, 0.0, 0.0, 0.0)));  // k_p e₁ = 2.75 V
  // k_p e₁ + k_i I stops just below 5 V: the step that would cross the limit is refused,
  // so the output ends within one step k_i e₁ Ts of it.
  EXPECT_LE(v, 5.0 + 1e-5);
  EXPECT_GT(v, 5.0 - 10.0 * 0.5 * 1e-3 - 1e-5);
  EXPECT_NEAR(double(c.integral()), (5.0 - 2.75) / 10.0, 1e-3);

  // Reversed error unwinds the integral again (integration is allowed when it helps).
  const S before = c.integral();
  (void)c.update(input<S>(-0.1, 0.0, 0.0, 0.0));
  EXPECT_LT(c.integral(), before);
}

TYPED_TEST(PidTest, NonFiniteMeasurementDoesNotCorruptTheIntegral) {
  using S = TypeParam;
  PidController<S> pid;
  (void)pid.update(input<S>(1.0, 0.0, 0.0, 0.0));
  const S before = pid.integral();
  const S v = pid.update(input<S>(1.0, 0.0, std::numeric_limits<double>::quiet_NaN(), 0.0));
  EXPECT_FALSE(std::isfinite(v));  // the loop turns this into 0 V and a fault
  EXPECT_EQ(pid.integral(), before);
}

}  // namespace
}  // namespace dcservo
