// StateVariableFilterBank (robust/state_variable_filter.hpp) against the closed
// forms of F(s) = λ²/(s + λ)²: the step response c_f = 1 − e^(−λt)(1 + λt), a
// ramp started with its speed as free response (ω̇_f − ω₀ċ_f = 0), the gain
// λ²/(λ² + ω²) on a sine, and the steady state of a held voltage.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/robust/state_variable_filter.hpp"

using dcservo::robust::StateVariableFilterBank;

namespace {
constexpr double kTs = 1e-3, kLambda = 10.0;
}

TEST(StateVariableFilter, StepResponseOfTheConstantFilter) {
  StateVariableFilterBank<double> f(kLambda);
  f.restart(0.0, 0.0);
  for (int k = 1; k <= 2000; ++k) {
    f.advance(0.0, 0.0, 0.0, kTs);
    const double t = k * kTs;
    ASSERT_NEAR(f.constant(), 1.0 - std::exp(-kLambda * t) * (1.0 + kLambda * t), 1e-10) << k;
  }
}

TEST(StateVariableFilter, RampStartedWithItsSpeedHasNoAccelerationAndVelocitySpeedTimesConstant) {
  for (double w0 : {2.0, -7.5}) {
    StateVariableFilterBank<double> f(kLambda);
    const double theta0 = 0.3;
    f.restart(theta0, w0);
    for (int k = 1; k <= 3000; ++k) {
      const double from = theta0 + w0 * (k - 1) * kTs, to = theta0 + w0 * k * kTs;
      f.advance(1.0, from, to, kTs);
      // ω̇ = 0: the free response ω₀ċ_f is all there is in ω̇_f
      ASSERT_NEAR(f.acceleration(to), 0.0, 1e-8 * std::abs(w0) * kLambda) << k;
      // sF[θ₀ + ω₀t] = ω₀ F[1] from rest at θ₀
      ASSERT_NEAR(f.velocity(), w0 * f.constant(), 1e-9 * std::abs(w0)) << k;
    }
    EXPECT_NEAR(f.voltage(), 1.0, 1e-9);  // F1 of the held voltage has settled
  }
}

TEST(StateVariableFilter, SineIsPassedWithTheGainOfF) {
  const double w = 3.0;  // rad/s
  StateVariableFilterBank<double> f(kLambda);
  f.restart(0.0, 0.0);
  double peak = 0.0;
  for (int k = 1; k <= 20000; ++k) {
    f.advance(0.0, std::sin(w * (k - 1) * kTs), std::sin(w * k * kTs), kTs);
    if (k > 10000) peak = std::max(peak, std::abs(f.velocity()));
  }
  // |sF(jω)| = ω λ²/(λ² + ω²) for θ = sin ωt
  EXPECT_NEAR(peak, w * kLambda * kLambda / (kLambda * kLambda + w * w), 1e-4);
}

TEST(StateVariableFilter, NonFiniteRestartVelocityIsTakenAsZero) {
  StateVariableFilterBank<double> f(kLambda);
  f.restart(1.0, NAN);
  f.advance(0.0, 1.0, 1.0, kTs);
  EXPECT_TRUE(std::isfinite(f.acceleration(1.0)));
  EXPECT_NEAR(f.acceleration(1.0), 0.0, 1e-12);
}

TEST(StateVariableFilter, FloatFollowsTheSameClosedForm) {
  StateVariableFilterBank<float> f{float(kLambda)};
  f.restart(0.0f, 0.0f);
  for (int k = 1; k <= 1000; ++k) f.advance(0.0f, 0.0f, 0.0f, float(kTs));
  EXPECT_NEAR(f.constant(), 1.0 - std::exp(-kLambda) * (1.0 + kLambda), 1e-5);
}
