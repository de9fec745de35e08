// LoadStepGuard (robust/load_step_guard.hpp): quiet loads are never held; a
// step Δ in d̂ is held for ln(Δ/(κ_d s_d))/λ_h, the time the low-pass takes to
// come within κ_d s_d; the pause after the start counts excited samples only;
// a hold longer than 10/λ_h lets go; an episode ends after a quiet holdoff.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/robust/load_step_guard.hpp"

using dcservo::robust::LoadStepGuard;

namespace {
constexpr double kTs = 1e-3, kLambdaH = 2.0, kKappa = 4.0;
const double kAlpha = 1.0 - std::exp(-kLambdaH * kTs);
constexpr int kHoldoff = 300;

/// Runs `n` samples of a constant d̂; returns how many were held.
int run(LoadStepGuard<double>& g, double load, int n, bool excited = true) {
  int held = 0;
  for (int k = 0; k < n; ++k) {
    if (g.holds(load, kAlpha, excited, kTs, kHoldoff)) {
      ++held;
      g.held();
    } else {
      g.quiet(kHoldoff);
    }
  }
  return held;
}
}  // namespace

TEST(LoadStepGuard, AStepIsHeldUntilTheLowPassHasCaughtUp) {
  LoadStepGuard<double> g(kKappa);
  g.reset();
  g.observed(100.0);
  EXPECT_EQ(run(g, 100.0, 2000), 0);  // a constant load: never held
  const double delta = 500.0, s_d = g.scale();  // s_d learns from quiet samples only: fixed while held
  const int held = run(g, 100.0 + delta, 10000);
  // Δ(1 − α)ⁿ ≤ κ_d s_d after n = ln(Δ/(κ_d s_d))/−ln(1 − α) samples
  const double expected = std::log(delta / (kKappa * s_d)) / -std::log(1.0 - kAlpha);
  EXPECT_NEAR(held, expected, 2.0);
  EXPECT_NEAR(g.level(), 100.0 + delta, kKappa);
}

TEST(LoadStepGuard, PauseAfterTheStartCountsExcitedSamples) {
  LoadStepGuard<double> g(kKappa);
  g.reset();
  g.observed(0.0);
  // the pause: not held, however large the step, while the samples are not excited
  EXPECT_EQ(run(g, 1e4, 5000, false), 0);
  LoadStepGuard<double> h(kKappa);
  h.reset();
  h.observed(0.0);
  EXPECT_EQ(run(h, 0.0, kHoldoff, true), 0);  // the pause ran out in excited samples
  EXPECT_GT(run(h, 1e4, 10), 0);
}

TEST(LoadStepGuard, LetsGoAfterTenHighPassTimeConstants) {
  LoadStepGuard<double> g(kKappa);
  g.reset();
  g.observed(0.0);
  run(g, 0.0, kHoldoff);  // the pause
  // a ramp of d̂: the departure from the low-pass stays about slope/λ_h ≫ κ_d s_d
  int first_quiet = -1;
  double load = 1000.0;  // a step, then a ramp
  for (int k = 1; k < 20000 && first_quiet < 0; ++k) {
    load += 1000.0 * kTs;
    if (g.holds(load, kAlpha, true, kTs, kHoldoff)) {
      g.held();
    } else {
      first_quiet = k;
    }
  }
  EXPECT_NEAR(first_quiet, 10.0 / kAlpha, 2.0);
  EXPECT_EQ(g.level(), load);  // d̄_g starts again at d̂
  EXPECT_EQ(run(g, load + 1e4, kHoldoff - 1), 0);  // and the guard pauses
}

TEST(LoadStepGuard, EpisodeEndsAfterAQuietHoldoff) {
  LoadStepGuard<double> g(kKappa);
  g.reset();
  g.observed(0.0);
  run(g, 0.0, kHoldoff);
  g.begin_episode();  // inside a held sample
  g.held();
  run(g, 0.0, kHoldoff - 1);
  EXPECT_TRUE(g.in_episode());
  run(g, 0.0, 1);
  EXPECT_FALSE(g.in_episode());
}

TEST(LoadStepGuard, NothingIsHeldBeforeTheFirstObservation) {
  LoadStepGuard<double> g(kKappa);
  g.reset();
  run(g, 0.0, kHoldoff);
  EXPECT_EQ(run(g, 1e4, 100), 0);
  g.restart();
  g.observed(5.0);
  EXPECT_EQ(g.level(), 5.0);
}
