// Tests of dcservo/motion_profile.hpp against the closed forms of the
// time-optimal rest-to-rest moves: trapezoid T = d/v + v/a (d ≥ v²/a),
// triangle T = 2√(d/a), constant-jerk S-curve T = 4T_j + 2T_a + T_v from its
// own closed form; limits never exceeded; θ_d, ω_d continuous and consistent
// with ω̇_d; waypoints reached at rest and dwelt at.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dcservo/motion_profile.hpp"
#include "dcservo/reference.hpp"

namespace dcservo {
namespace {

struct Built {
  std::vector<ProfilePhase> phases;
  std::vector<SegmentTiming> timing;
};

Built build(double start, std::vector<Waypoint> wps, MotionLimits lim) {
  Built b;
  b.phases.resize(kPhasesPerWaypoint * wps.size());
  b.timing.resize(wps.size());
  const std::size_t n = build_profile(start, wps, lim, b.phases, b.timing);
  EXPECT_GT(n, 0u);
  b.phases.resize(n);
  return b;
}

// Samples the profile finely: the largest |ω|, |ω̇|, |jerk| (by differences of ω̇), and the
// largest jump of θ and ω between neighbouring samples.
struct Extremes {
  double v = 0, a = 0, j = 0, jump_theta = 0, jump_omega = 0;
};
Extremes scan(const std::vector<ProfilePhase>& phases, double t1, double h) {
  Extremes e;
  ProfileValue prev = evaluate_profile(phases, 0.0);
  for (double t = h; t <= t1; t += h) {
    const ProfileValue p = evaluate_profile(phases, t);
    e.v = std::max(e.v, std::abs(p.velocity_rad_per_s));
    e.a = std::max(e.a, std::abs(p.acceleration_rad_per_s2));
    e.j = std::max(e.j, std::abs(p.acceleration_rad_per_s2 - prev.acceleration_rad_per_s2) / h);
    e.jump_theta = std::max(e.jump_theta, std::abs(p.angle_rad - prev.angle_rad));
    e.jump_omega = std::max(e.jump_omega, std::abs(p.velocity_rad_per_s - prev.velocity_rad_per_s));
    prev = p;
  }
  return e;
}

TEST(MotionProfile, TrapezoidDurationAndLimits) {
  const double d = 2.0, v = 1.5, a = 4.0;  // d ≥ v²/a = 0.5625: trapezoid
  ASSERT_GE(d, v * v / a);
  const Built b = build(0.3, {{0.3 + d, 0.0, {}}}, {v, a, 0.0});
  const double expected = d / v + v / a;
  EXPECT_NEAR(b.timing[0].arrive_s - b.timing[0].start_s, expected, 1e-12);
  EXPECT_NEAR(move_duration_s(d, v, a), expected, 1e-12);
  const Extremes e = scan(b.phases, expected + 0.5, 1e-4);
  EXPECT_LE(e.v, v * (1 + 1e-12));
  EXPECT_NEAR(e.v, v, 1e-9);  // the cruise is at the limit
  EXPECT_LE(e.a, a * (1 + 1e-12));
  EXPECT_LT(e.jump_theta, v * 1e-4 * 1.001);  // θ continuous
  EXPECT_LT(e.jump_omega, a * 1e-4 * 1.001);  // ω continuous (ω̇ jumps: trapezoid)
  const ProfileValue end = evaluate_profile(b.phases, expected + 0.1);
  EXPECT_DOUBLE_EQ(end.angle_rad, 0.3 + d);
  EXPECT_EQ(end.velocity_rad_per_s, 0.0);
  EXPECT_NEAR(evaluate_profile(b.phases, expected - 1e-9).angle_rad, 0.3 + d, 1e-9);
}

TEST(MotionProfile, TriangleWhenShort) {
  const double d = 0.2, v = 1.5, a = 4.0;  // d < v²/a: the limit v is never reached
  const Built b = build(0.0, {{-d, 0.0, {}}}, {v, a, 0.0});  // backwards
  const double expected = 2.0 * std::sqrt(d / a);
  EXPECT_NEAR(b.timing[0].arrive_s, expected, 1e-12);
  const Extremes e = scan(b.phases, expected + 0.1, 1e-5);
  EXPECT_NEAR(e.v, std::sqrt(d * a), 1e-4);
  EXPECT_LE(e.v, v);
  EXPECT_LE(e.a, a * (1 + 1e-12));
  EXPECT_NEAR(evaluate_profile(b.phases, 1.0).angle_rad, -d, 1e-15);
}

// The constant-jerk profile: every case of which limit is reached. The
// duration is checked against the closed form of the profile's phases
// (T = 4T_j + 2T_a + T_v with T_j = a/j, T_a = v/a − a/j, T_v = (d − v(v/a + a/j))/v
// when both limits are reached; others computed independently below).
TEST(MotionProfile, SCurveJerkLimitedEveryCase) {
  struct Case {
    double d, v, a, j, expected;
  };
  const double v = 2.0, a = 5.0, j = 50.0;
  // 1. v and a reached: d large.
  const double d1 = 3.0;
  const double t1 = d1 / v + v / a + a / j;
  // 2. v reached, a not (v < a²/j): j small... a² / j = 25/4 > v = 2 with j = 4.
  const double j2 = 4.0, d2 = 5.0;
  const double tj2 = std::sqrt(v / j2), t2 = d2 / v + 2 * tj2;  // 4T_j + T_v, T_v = d/v − 2T_j
  // 3. a reached, v not: d between 2a³/j² and v(v/a + a/j).
  const double d3 = 0.8;  // 2a³/j² = 0.1, v(v/a + a/j) = 1.0
  const double vp3 = 0.5 * a * (-a / j + std::sqrt(a * a / (j * j) + 4 * d3 / a));
  const double t3 = 4 * (a / j) + 2 * (vp3 / a - a / j);
  // 4. neither: d < 2a³/j²: T = 4 (d/2j)^(1/3).
  const double d4 = 0.05;
  const double t4 = 4 * std::cbrt(d4 / (2 * j));
  for (const Case& c : {Case{d1, v, a, j, t1}, Case{d2, v, a, j2, t2}, Case{d3, v, a, j, t3}, Case{d4, v, a, j, t4}}) {
    const Built b = build(0.0, {{c.d, 0.0, {}}}, {c.v, c.a, c.j});
    EXPECT_NEAR(b.timing[0].arrive_s, c.expected, 1e-12) << "d = " << c.d;
    EXPECT_NEAR(move_duration_s(c.d, c.v, c.a, c.j), c.expected, 1e-12);
    const Extremes e = scan(b.phases, c.expected + 0.2, 1e-5);
    EXPECT_LE(e.v, c.v * (1 + 1e-9)) << "d = " << c.d;
    EXPECT_LE(e.a, c.a * (1 + 1e-9)) << "d = " << c.d;
    EXPECT_LE(e.j, c.j * (1 + 1e-6)) << "d = " << c.d;
    EXPECT_LT(e.jump_omega, c.a * 1e-5 * 1.01);
    const ProfileValue end = evaluate_profile(b.phases, c.expected);
    EXPECT_NEAR(end.angle_rad, c.d, 1e-12);
    // Continuous at the arrival: the last motion phase ends where the dwell starts.
    const ProfileValue before = evaluate_profile(b.phases, c.expected - 1e-12);
    EXPECT_NEAR(before.angle_rad, c.d, 1e-9);
    EXPECT_NEAR(before.velocity_rad_per_s, 0.0, 1e-9);
    EXPECT_NEAR(before.acceleration_rad_per_s2, 0.0, 1e-9);
  }
}

TEST(MotionProfile, WaypointsDwellsOverridesAndSegments) {
  const MotionLimits lim{1.0, 2.0, 0.0};
  Waypoint w1{1.0, 0.5, {}}, w2{1.0, 0.25, {}}, w3{-0.5, 0.0, {3.0, 6.0, 0.0}};
  const Built b = build(0.0, {w1, w2, w3}, lim);
  ASSERT_EQ(b.timing.size(), 3u);
  const double m1 = move_duration_s(1.0, 1.0, 2.0);
  EXPECT_NEAR(b.timing[0].arrive_s, m1, 1e-12);
  EXPECT_NEAR(b.timing[0].end_s, m1 + 0.5, 1e-12);
  // Segment 2 does not move (same angle): it only dwells.
  EXPECT_NEAR(b.timing[1].start_s, m1 + 0.5, 1e-12);
  EXPECT_NEAR(b.timing[1].arrive_s, m1 + 0.5, 1e-12);
  EXPECT_NEAR(b.timing[2].start_s, m1 + 0.75, 1e-12);
  // Segment 3 uses its own limits.
  EXPECT_NEAR(b.timing[2].arrive_s - b.timing[2].start_s, move_duration_s(1.5, 3.0, 6.0), 1e-12);
  EXPECT_TRUE(std::isinf(b.timing[2].end_s));
  EXPECT_EQ(evaluate_profile(b.phases, 0.0).segment, 1u);
  EXPECT_EQ(evaluate_profile(b.phases, m1 + 0.6).segment, 2u);
  EXPECT_EQ(evaluate_profile(b.phases, m1 + 0.8).segment, 3u);
  EXPECT_EQ(evaluate_profile(b.phases, 100.0).segment, 3u);
  EXPECT_DOUBLE_EQ(evaluate_profile(b.phases, 100.0).angle_rad, -0.5);
  EXPECT_DOUBLE_EQ(evaluate_profile(b.phases, m1 + 0.25).angle_rad, 1.0);  // dwelling
  const Extremes e = scan(b.phases, 8.0, 1e-4);
  EXPECT_LE(e.v, 3.0 * (1 + 1e-12));
  EXPECT_LE(e.a, 6.0 * (1 + 1e-12));
}

TEST(MotionProfile, TooSmallSpanGivesZero) {
  std::vector<ProfilePhase> out(3);
  const std::vector<Waypoint> w{{1.0, 0.0, {}}};
  EXPECT_EQ(build_profile(0.0, w, {1.0, 2.0, 10.0}, out), 0u);
}

TEST(MotionProfile, ReferenceCarriesSegmentAndDerivatives) {
  const Built b = build(0.0, {{1.0, 0.2, {}}, {0.0, 0.0, {}}}, {2.0, 8.0, 100.0});
  ReferenceComponent<double> c;
  c.type = ReferenceKind::move;
  Reference<double> ref(c, 0.25);
  ref.set_profile(b.phases);
  const double h = 1e-6;
  for (double t = 0.01; t < 2.0; t += 0.0137) {
    const auto s = ref.evaluate(t), p = ref.evaluate(t + h), m = ref.evaluate(t - h);
    EXPECT_NEAR(s.velocity_rad_per_s, (p.angle_rad - m.angle_rad) / (2 * h), 1e-6);
    EXPECT_NEAR(s.acceleration_rad_per_s2, (p.velocity_rad_per_s - m.velocity_rad_per_s) / (2 * h), 1e-4);
  }
  EXPECT_DOUBLE_EQ(ref.evaluate(0.0).angle_rad, 0.25);  // at rest at the start (plus the offset)
  EXPECT_EQ(ref.evaluate(0.0).segment, 1u);
  EXPECT_EQ(ref.evaluate(b.timing[1].start_s + 1e-9).segment, 2u);
  // Float evaluation sees the same segments.
  Reference<float> rf;
  rf.set_profile(b.phases);
  EXPECT_EQ(rf.evaluate(float(b.timing[1].start_s + 0.01)).segment, 2u);
}

}  // namespace
}  // namespace dcservo
