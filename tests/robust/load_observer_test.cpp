// LoadObserver (robust/load_observer.hpp): on the exact first-order plant
// ω̇ = −Aω + Bv − d, with the true A and B, d̂ is d (for both filter
// bandwidths); d̂ is clipped to ±load_max; the trend and its snapshots give the
// load as it was 0.2–0.4 s before a restart.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/gaussian_noise.hpp"
#include "dcservo/robust/load_observer.hpp"

using dcservo::robust::LoadObserver;
using dcservo::robust::StateVariableFilterBank;

namespace {
constexpr double kA = 45.0, kB = 1074.0, kTs = 1e-3;

/// Exact solution of ω̇ = −Aω + Bv − d over one period with v held.
void plant_step(double& theta, double& omega, double v, double d) {
  const double ss = (kB * v - d) / kA, e = std::exp(-kA * kTs);
  theta += ss * kTs + (omega - ss) * (1.0 - e) / kA;
  omega = ss + (omega - ss) * e;
}
}  // namespace

TEST(LoadObserver, ClosesTheModelWithTheTrueParameters) {
  for (double lambda : {10.0, 50.0}) {
    StateVariableFilterBank<double> bank(lambda);
    LoadObserver<double> obs(1e5);
    obs.reset(0.0);
    dcservo::GaussianNoise rng(7);
    double theta = 0.0, omega = 0.0, v = 0.0;
    const double d = 300.0;
    bank.restart(theta, omega);
    int hold = 0, observed = 0;
    for (int k = 0; k < 3000; ++k) {
      if (hold-- <= 0) {
        v = 1.5 + 1.2 * (2.0 * rng.uniform() - 1.0);
        hold = 20 + int(60 * rng.uniform());
      }
      const double from = theta;
      plant_step(theta, omega, v, d);
      bank.advance(v, from, theta, kTs);
      if (obs.observe(bank, kA, kB, theta)) ++observed;
      if (k > 1000) {
        ASSERT_NEAR(obs.load(), d, 1e-3 * d) << lambda << " " << k;
      }
    }
    EXPECT_GT(observed, 2500);  // from c_f > 0.5 on
  }
}

TEST(LoadObserver, NothingBeforeTheConstantFilterIsHalfWayAndClippedAfter) {
  StateVariableFilterBank<double> bank(10.0);
  LoadObserver<double> obs(50.0);
  obs.reset(1e9);
  EXPECT_EQ(obs.load(), 50.0);  // the initial load is clipped too
  bank.restart(0.0, 0.0);
  bank.advance(0.0, 0.0, 0.0, kTs);
  EXPECT_FALSE(obs.observe(bank, kA, kB, 0.0));  // c_f ≪ 0.5
  EXPECT_EQ(obs.load(), 50.0);
  for (int k = 0; k < 1000; ++k) bank.advance(5.0, 0.0, 0.0, kTs);  // held at rest under 5 V: d = B·5
  EXPECT_TRUE(obs.observe(bank, kA, kB, 0.0));
  EXPECT_EQ(obs.load(), 50.0);
  EXPECT_NEAR(LoadObserver<double>::closing_load(bank, kA, kB, 0.0), kB * 5.0, 1e-3 * kB * 5.0);
}

TEST(LoadObserver, TrendAtARestartIsTheLoadBeforeTheChange) {
  LoadObserver<double> obs(1e5);
  obs.reset(0.0);
  const double alpha = 1.0 - std::exp(-2.0 * kTs);
  const int snapshot = 200;
  obs.set(100.0);
  for (int k = 0; k < 10000; ++k) obs.track(alpha, snapshot);
  EXPECT_NEAR(obs.trend(), 100.0, 1e-6);
  obs.set(900.0);  // a load step
  for (int k = 0; k < 150; ++k) obs.track(alpha, snapshot);
  obs.mark_restart();  // 0.15 s later: the older snapshot is from before the step
  EXPECT_NEAR(obs.load_at_restart(), 100.0, 1e-6);
  for (int k = 0; k < 450; ++k) obs.track(alpha, snapshot);
  obs.mark_restart();  // 0.6 s later: both snapshots are after it
  EXPECT_GT(obs.load_at_restart(), 200.0);
  // the trend is the first-order low-pass e^(−λ_h t) of the step
  EXPECT_NEAR(obs.trend(), 900.0 - 800.0 * std::pow(1.0 - alpha, 600), 1e-6);
}
