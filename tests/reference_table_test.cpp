// Tests of dcservo/reference_table.hpp: a sine sampled into a table is
// reproduced within the cubic Hermite error bound (h⁴/384·max|θ⁽⁴⁾| with
// exact velocities; plus 2·(4/27)·h·h²/6·max|θ⁽³⁾| with the three-point
// velocities), the rows themselves exactly, the ends held at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dcservo/reference.hpp"
#include "dcservo/reference_table.hpp"

namespace dcservo {
namespace {

constexpr double kPi = 3.141592653589793;

std::vector<TablePoint> sine_table(double amplitude, double w, double h, int rows, bool with_velocity) {
  std::vector<TablePoint> t;
  for (int i = 0; i < rows; ++i) {
    const double ti = i * h;
    t.push_back({ti, amplitude * std::sin(w * ti), with_velocity ? amplitude * w * std::cos(w * ti) : 0.0});
  }
  if (!with_velocity) estimate_table_velocities(t);
  return t;
}

double worst_error(const std::vector<TablePoint>& t, double amplitude, double w) {
  double worst = 0.0;
  const double t1 = t.back().t_s;
  for (double x = 0.0; x <= t1; x += t1 / 20011.0)
    worst = std::max(worst, std::abs(evaluate_table(t, x).angle_rad - amplitude * std::sin(w * x)));
  return worst;
}

TEST(ReferenceTable, SineWithinHermiteBoundExactVelocities) {
  const double amp = 1.2, w = 2 * kPi * 0.5;
  for (double h : {0.1, 0.05, 0.02}) {
    const auto t = sine_table(amp, w, h, int(4.0 / h) + 1, true);
    const double bound = std::pow(h, 4) / 384.0 * amp * std::pow(w, 4);
    const double err = worst_error(t, amp, w);
    EXPECT_LE(err, bound) << "h = " << h;
    EXPECT_GT(err, 0.05 * bound) << "h = " << h;  // the bound is tight in order, not loose by far
  }
}

TEST(ReferenceTable, SineWithinBoundThreePointVelocities) {
  const double amp = 1.2, w = 2 * kPi * 0.5;
  for (double h : {0.05, 0.02}) {
    auto t = sine_table(amp, w, h, int(4.0 / h) + 1, false);
    // The one-sided end slopes are first order: check the interior rows' intervals.
    const double bound = std::pow(h, 4) / 384.0 * amp * std::pow(w, 4) +
                         2.0 * (4.0 / 27.0) * h * h * h / 6.0 * amp * std::pow(w, 3);
    double worst = 0.0;
    for (double x = h; x <= t.back().t_s - h; x += h / 97.0)
      worst = std::max(worst, std::abs(evaluate_table(t, x).angle_rad - amp * std::sin(w * x)));
    EXPECT_LE(worst, bound) << "h = " << h;
  }
}

TEST(ReferenceTable, RowsExactDerivativesConsistentEndsHeld) {
  const auto t = sine_table(0.7, 3.0, 0.05, 41, true);
  for (const TablePoint& p : t) {
    EXPECT_NEAR(evaluate_table(t, p.t_s).angle_rad, p.angle_rad, 1e-15);
  }
  const double h = 1e-6;
  for (double x = 0.013; x < 1.99; x += 0.0311) {
    const auto s = evaluate_table(t, x), p = evaluate_table(t, x + h), m = evaluate_table(t, x - h);
    EXPECT_NEAR(s.velocity_rad_per_s, (p.angle_rad - m.angle_rad) / (2 * h), 1e-6);
    EXPECT_NEAR(s.acceleration_rad_per_s2, (p.velocity_rad_per_s - m.velocity_rad_per_s) / (2 * h), 1e-3);
  }
  EXPECT_DOUBLE_EQ(evaluate_table(t, -1.0).angle_rad, t.front().angle_rad);
  EXPECT_DOUBLE_EQ(evaluate_table(t, 10.0).angle_rad, t.back().angle_rad);
  EXPECT_EQ(evaluate_table(t, 10.0).velocity_rad_per_s, 0.0);
  // Through a Reference.
  Reference<double> ref;
  ref.set_table(t);
  EXPECT_DOUBLE_EQ(ref.evaluate(0.5).angle_rad, evaluate_table(t, 0.5).angle_rad);
  EXPECT_EQ(ref.evaluate(0.5).segment, 0u);
}

}  // namespace
}  // namespace dcservo
