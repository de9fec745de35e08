// Tests of dcservo/reference.hpp: analytic ω_d and ω̇_d against central
// differences of θ_d and ω_d, for every component kind and for sums.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/reference.hpp"

namespace dcservo {
namespace {

constexpr double kPi = 3.141592653589793;

// Checks ω_d ≈ dθ_d/dt and ω̇_d ≈ dω_d/dt by central differences at each t.
template <typename Ref>
void expect_consistent_derivatives(const Ref& ref, double t0, double t1, int points) {
  const double h = 1e-6;
  for (int n = 0; n <= points; ++n) {
    const double t = t0 + (t1 - t0) * n / points;
    const auto s = ref.evaluate(t);
    const auto plus = ref.evaluate(t + h), minus = ref.evaluate(t - h);
    const double dtheta = (plus.angle_rad - minus.angle_rad) / (2 * h);
    const double domega = (plus.velocity_rad_per_s - minus.velocity_rad_per_s) / (2 * h);
    EXPECT_NEAR(s.velocity_rad_per_s, dtheta, 1e-6 * (1.0 + std::abs(dtheta))) << "t = " << t;
    EXPECT_NEAR(s.acceleration_rad_per_s2, domega, 1e-5 * (1.0 + std::abs(domega))) << "t = " << t;
  }
}

TEST(Reference, RampDerivatives) {
  ReferenceComponent<double> c;
  c.type = ReferenceKind::ramp;
  c.slope_rad_per_s = 1.25;
  c.start_s = 0.5;
  const Reference<double> ref(c);
  expect_consistent_derivatives(ref, 0.6, 5.0, 50);
  EXPECT_DOUBLE_EQ(ref.evaluate(2.5).angle_rad, 1.25 * 2.0);
  EXPECT_DOUBLE_EQ(ref.evaluate(0.4).angle_rad, 0.0);  // inactive before its start
  EXPECT_DOUBLE_EQ(ref.evaluate(0.4).velocity_rad_per_s, 0.0);
}

TEST(Reference, SineDerivatives) {
  ReferenceComponent<double> c;
  c.type = ReferenceKind::sine;
  c.amplitude_rad = 0.8;
  c.frequency_hz = 1.7;
  c.phase_rad = 0.3;
  const Reference<double> ref(c);
  expect_consistent_derivatives(ref, 0.001, 3.0, 97);
  const auto s = ref.evaluate(0.2);
  const double w = 2 * kPi * 1.7, arg = w * 0.2 + 0.3;
  EXPECT_NEAR(s.angle_rad, 0.8 * std::sin(arg), 1e-14);
  EXPECT_NEAR(s.velocity_rad_per_s, 0.8 * w * std::cos(arg), 1e-12);
  EXPECT_NEAR(s.acceleration_rad_per_s2, -0.8 * w * w * std::sin(arg), 1e-10);
}

TEST(Reference, SmoothedStepIsMinimumJerk) {
  ReferenceComponent<double> c;
  c.type = ReferenceKind::step;
  c.height_rad = 2.0;
  c.rise_time_s = 0.4;
  c.start_s = 1.0;
  const Reference<double> ref(c);
  expect_consistent_derivatives(ref, 1.0 + 1e-4, 1.4 - 1e-4, 80);
  // Starts and ends at rest: θ, ω, ω̇ continuous at both ends of the rise.
  for (double t : {1.0, 1.4}) {
    const auto before = ref.evaluate(t - 1e-9), after = ref.evaluate(t + 1e-9);
    EXPECT_NEAR(before.angle_rad, after.angle_rad, 1e-6);
    EXPECT_NEAR(after.velocity_rad_per_s, 0.0, 1e-6);
    EXPECT_NEAR(after.acceleration_rad_per_s2, 0.0, 1e-4);
  }
  EXPECT_DOUBLE_EQ(ref.evaluate(1.4).angle_rad, 2.0);
  EXPECT_DOUBLE_EQ(ref.evaluate(9.0).angle_rad, 2.0);
  EXPECT_NEAR(ref.evaluate(1.2).angle_rad, 1.0, 1e-12);  // symmetric: halfway at mid-rise
  // Peak velocity of the minimum-jerk profile: 1.875·a/T_r at mid-rise.
  EXPECT_NEAR(ref.evaluate(1.2).velocity_rad_per_s, 1.875 * 2.0 / 0.4, 1e-12);
  // Monotone rise.
  double previous = -1.0;
  for (int n = 0; n <= 100; ++n) {
    const double theta = ref.evaluate(1.0 + 0.4 * n / 100).angle_rad;
    EXPECT_GE(theta, previous);
    previous = theta;
  }
}

TEST(Reference, IdealStepHasNoDerivatives) {
  ReferenceComponent<double> c;
  c.type = ReferenceKind::step;
  c.height_rad = 0.5;
  c.start_s = 0.25;
  const Reference<double> ref(c);
  EXPECT_DOUBLE_EQ(ref.evaluate(0.2).angle_rad, 0.0);
  const auto s = ref.evaluate(0.25);
  EXPECT_DOUBLE_EQ(s.angle_rad, 0.5);
  EXPECT_DOUBLE_EQ(s.velocity_rad_per_s, 0.0);
  EXPECT_DOUBLE_EQ(s.acceleration_rad_per_s2, 0.0);
}

TEST(Reference, SumOfComponentsIsSumOfValues) {
  ReferenceComponent<double> ramp, sine, step;
  ramp.type = ReferenceKind::ramp;
  ramp.slope_rad_per_s = -0.5;
  sine.type = ReferenceKind::sine;
  sine.amplitude_rad = 0.3;
  sine.frequency_hz = 2.0;
  sine.start_s = 0.5;
  step.type = ReferenceKind::step;
  step.height_rad = 1.0;
  step.rise_time_s = 1.0;
  step.start_s = 1.0;
  Reference<double> sum(ramp, 0.1);
  ASSERT_TRUE(sum.add(sine));
  ASSERT_TRUE(sum.add(step));
  EXPECT_EQ(sum.size(), 3);
  expect_consistent_derivatives(sum, 1.01, 1.99, 40);
  for (double t : {0.0, 0.7, 1.3, 2.5}) {
    const auto a = ramp.evaluate(t), b = sine.evaluate(t), c = step.evaluate(t), s = sum.evaluate(t);
    EXPECT_NEAR(s.angle_rad, 0.1 + a.angle_rad + b.angle_rad + c.angle_rad, 1e-14);
    EXPECT_NEAR(s.velocity_rad_per_s, a.velocity_rad_per_s + b.velocity_rad_per_s + c.velocity_rad_per_s, 1e-13);
    EXPECT_NEAR(s.acceleration_rad_per_s2,
                a.acceleration_rad_per_s2 + b.acceleration_rad_per_s2 + c.acceleration_rad_per_s2, 1e-12);
  }
}

TEST(Reference, CapacityIsBounded) {
  Reference<double> ref;
  ReferenceComponent<double> c;
  for (int n = 0; n < Reference<double>::kMaxComponents; ++n) EXPECT_TRUE(ref.add(c));
  EXPECT_FALSE(ref.add(c));
  EXPECT_EQ(ref.size(), Reference<double>::kMaxComponents);
}

TEST(Reference, PaperDefaults) {
  const auto ramp = paper_ramp<double>();
  EXPECT_NEAR(ramp.evaluate(2.0).angle_rad, kPi, 1e-12);  // 90°/s for 2 s
  const auto sine = paper_sine<double>();
  EXPECT_NEAR(sine.evaluate(0.5).angle_rad, kPi / 2, 1e-12);  // peak at a quarter period of 0.5 Hz
  EXPECT_NEAR(sine.evaluate(0.0).velocity_rad_per_s, kPi / 2 * kPi, 1e-12);
}

TEST(Reference, FloatAgreesWithDouble) {
  const auto d = paper_sine<double>();
  const auto f = paper_sine<float>();
  for (double t = 0.0; t < 10.0; t += 0.37) {
    EXPECT_NEAR(double(f.evaluate(float(t)).angle_rad), d.evaluate(t).angle_rad, 2e-5);
    EXPECT_NEAR(double(f.evaluate(float(t)).acceleration_rad_per_s2), d.evaluate(t).acceleration_rad_per_s2, 2e-4);
  }
}

}  // namespace
}  // namespace dcservo
