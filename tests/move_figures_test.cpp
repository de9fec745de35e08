// Tests of dcservo/move_figures.hpp against the closed forms of a linear
// second-order step response y(t) = 1 − e^{−ζω_n t}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t):
// overshoot e^{−ζπ/√(1−ζ²)}, the settling time within one sample of the
// analytic last crossing of the band, the rise time within one sample of the
// analytic 10 % and 90 % crossings; then on a closed loop (PD on the plant with
// negligible L, where the continuous closed loop is θ̈ + (A + B k_d)θ̇ + B k_p θ = B k_p θ_d)
// the same figures to 1 %; energy per segment sums to the run's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/move_figures.hpp"

namespace dcservo {
namespace {

constexpr double kPi = 3.141592653589793;

struct SecondOrder {
  double zeta, wn;
  [[nodiscard]] double y(double t) const {
    const double wd = wn * std::sqrt(1 - zeta * zeta);
    return 1 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
  }
  [[nodiscard]] double overshoot_pct() const { return 100 * std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta)); }
  /// The first t where y reaches `level` (bisection after a fine scan).
  [[nodiscard]] double first_reach(double level) const { return crossing([&](double t) { return y(t) >= level; }, true); }
  /// The last t where |y − 1| = band.
  [[nodiscard]] double last_exit(double band) const {
    return crossing([&](double t) { return std::abs(y(t) - 1) > band; }, false);
  }
  template <typename P>
  [[nodiscard]] double crossing(P pred, bool first) const {
    const double h = 1e-4, t1 = 20.0 / (zeta * wn);
    double lo = 0, hi = 0;
    if (first) {
      for (double t = 0; t < t1; t += h)
        if (pred(t)) { lo = t - h; hi = t; break; }
    } else {
      for (double t = t1; t > 0; t -= h)
        if (pred(t)) { lo = t; hi = t + h; break; }
    }
    for (int n = 0; n < 60; ++n) {
      const double m = 0.5 * (lo + hi);
      (pred(m) == first ? hi : lo) = m;
    }
    return 0.5 * (lo + hi);
  }
};

SampleRecord<double> record(double t, double theta) {
  SampleRecord<double> r{};
  r.t_s = t;
  r.theta_rad = theta;
  return r;
}

TEST(MoveFigures, AnalyticSecondOrderStep) {
  for (double zeta : {0.3, 0.5, 0.7}) {
    const SecondOrder s{zeta, 20.0};
    const double ts = 1e-3, from = 0.4, d = -1.5;  // a move downwards, not from 0
    std::vector<MoveFigures> rows{MoveFigures{SegmentTiming{1, 0.0, 0.0, 3.0, from, from + d}}};
    MoveFiguresAccumulator acc(rows, 0.02, 8.4, 0.042);
    for (int k = 0; k * ts < 3.0; ++k) acc.add(record(k * ts, from + d * s.y(k * ts)), ts);
    acc.finish();
    const MoveFigures& m = rows[0];
    SCOPED_TRACE(zeta);
    EXPECT_NEAR(m.overshoot_pct, s.overshoot_pct(), 0.01 * s.overshoot_pct());
    const double exit = s.last_exit(0.02);
    EXPECT_GE(m.settling_time_s, exit);
    EXPECT_LE(m.settling_time_s, exit + ts + 1e-12);
    const double rise = s.first_reach(0.9) - s.first_reach(0.1);
    EXPECT_NEAR(m.rise_time_s, rise, ts + 1e-12);
    // The mean over the second half of the dwell [1.5 s, 3 s) is below the envelope there.
    EXPECT_LT(m.steady_state_error_rad, std::abs(d) * std::exp(-zeta * s.wn * 1.5) / std::sqrt(1 - zeta * zeta));
  }
}

TEST(MoveFigures, NeverSettlesIsNaNAndNoMoveHasNoStepFigures) {
  std::vector<MoveFigures> rows{MoveFigures{SegmentTiming{1, 0.0, 0.0, 1.0, 0.0, 1.0}},
                                MoveFigures{SegmentTiming{2, 1.0, 1.0, 2.0, 1.0, 1.0}}};
  MoveFiguresAccumulator acc(rows, 0.02, 8.4, 0.042);
  for (int k = 0; k < 2000; ++k) acc.add(record(k * 1e-3, k < 1000 ? 0.5 : 1.01), 1e-3);
  acc.finish();
  EXPECT_TRUE(std::isnan(rows[0].settling_time_s));  // ends outside the band
  EXPECT_TRUE(std::isnan(rows[0].rise_time_s));      // never reached 90 %
  EXPECT_EQ(rows[0].samples, 1000u);
  EXPECT_TRUE(std::isnan(rows[1].settling_time_s));
  EXPECT_TRUE(std::isnan(rows[1].overshoot_pct));
  EXPECT_NEAR(rows[1].steady_state_error_rad, 0.01, 1e-12);
}

TEST(MoveFigures, ClosedLoopPdMatchesSecondOrderClosedForm) {
  LoopSettings<double> st;
  st.duration_s = 1.5;
  st.sample_time_s = 1e-4;
  st.integrator = Integrator::exact_zoh;
  st.motor.inductance_h = 1e-7;  // the plant without L, for practical purposes
  st.motor.voltage_limit_v = 1000.0;
  const double a = st.motor.first_order_a_per_s(), b = st.motor.first_order_b_rad_per_s2_per_v();
  const double zeta = 0.5, wn = 60.0;
  PidParameters<double> pd;
  pd.kp = wn * wn / b;
  pd.kd = (2 * zeta * wn - a) / b;
  pd.ki = 0.0;
  ReferenceComponent<double> step;
  step.type = ReferenceKind::step;
  step.height_rad = 1.0;
  ClosedLoop<double> loop(st, IdealSensor<double>(), Reference<double>(step), PidController<double>(pd));
  std::vector<MoveFigures> rows{MoveFigures{SegmentTiming{1, 0.0, 0.0, 1.5, 0.0, 1.0}}};
  MoveFiguresAccumulator acc(rows, 0.02, 8.4, 0.042);
  double last_electrical = 0.0;
  const Figures f = loop.run([&](const SampleRecord<double>& r) {
    acc.add(r, st.sample_time_s);
    last_electrical = r.energy_electrical_j;
  });
  acc.finish();
  const SecondOrder s{zeta, wn};
  EXPECT_NEAR(rows[0].overshoot_pct, s.overshoot_pct(), 0.01 * s.overshoot_pct());
  EXPECT_NEAR(rows[0].settling_time_s, s.last_exit(0.02), 0.01 * s.last_exit(0.02));
  const double rise = s.first_reach(0.9) - s.first_reach(0.1);
  EXPECT_NEAR(rows[0].rise_time_s, rise, 0.01 * rise);
  // One segment covers the run: its energies are the run's.
  EXPECT_NEAR(rows[0].energy_paper_j, f.energy_paper_j, 1e-9 * std::abs(f.energy_paper_j));
  EXPECT_NEAR(rows[0].energy_electrical_j, last_electrical, 1e-9 * std::abs(last_electrical));
  EXPECT_NEAR(rows[0].peak_voltage_v, pd.kp * 1.0, 1e-12);  // v(0) = k_p·1 rad
}

}  // namespace
}  // namespace dcservo
