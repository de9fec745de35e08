// Sliding mode control (paper Eqs. 16–32, docs/model.md §6): reaching in finite
// time and Lyapunov decrease off the surface, with exact parameters.
#include "dcservo/sliding_mode.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dcservo/dc_motor.hpp"

namespace {

using namespace dcservo;

TEST(SlidingMode, SignOfZeroIsZero) {
  EXPECT_EQ(sign_of(0.0), 0.0);
  EXPECT_EQ(sign_of(-0.0f), 0.0f);
  EXPECT_EQ(sign_of(-3.0), -1.0);
  EXPECT_EQ(sign_of(2.0f), 1.0f);
}

TEST(SlidingMode, Equation30WithGivenEstimate) {
  SlidingModeParameters<double> p;
  p.mode = SwitchingGainMode::fixed;
  p.c = 20.0;
  p.rho = 200.0;
  p.estimator.rls.initial_estimate = {45.0, 1000.0};
  SlidingModeController<double> smc(p);
  ControlInput<double> in;
  in.measurement = {0.1, 0.5};
  in.reference = {0.2, 1.0, 0.0};
  const double v = smc.update(in);  // first sample: the estimator only stores ω_m
  const double e1 = 0.1, e2 = 0.5, sigma = e2 + 20.0 * e1;
  EXPECT_NEAR(smc.signals().sigma, sigma, 1e-15);
  EXPECT_NEAR(v, (20.0 * e2 + 200.0) / 1000.0, 1e-15);
}

TEST(SlidingMode, BHatIsProjectedAboveBMin) {
  SlidingModeParameters<double> p;
  p.mode = SwitchingGainMode::fixed;
  p.estimator.rls.initial_estimate = {1.0, -5.0};  // a sign-wrong B̂
  p.estimator.b_bounds.b_min = 2.0;
  SlidingModeController<double> smc(p);
  ControlInput<double> in;
  in.reference = {1.0, 0.0, 0.0};
  const double v = smc.update(in);
  EXPECT_NEAR(v, (0.0 + p.rho) / 2.0, 1e-12);  // divided by b_min, not by −5
  EXPECT_EQ(smc.signals().b_hat, -5.0);   // the signal shows the raw estimate
}

// Exact parameters, ρ above the disturbance bound, ideal sensor, no saturation:
// σ reaches a band of width O((ρ + L)·Ts) no later than |σ(0)|/(ρ − L), stays
// there, and V = σ²/2 decreases at every sample outside it.
TEST(SlidingMode, ReachesTheSurfaceInFiniteTimeAndLyapunovDecreases) {
  MotorParameters<double> m = qube_servo_2<double>(Attachment::none);
  m.inductance_h = 1e-5;  // make the first-order model (Eq. 3) nearly exact
  m.voltage_limit_v = 100.0;
  const double ts = 1e-4;
  const int substeps = 100;
  ASSERT_TRUE(DcMotor<double>::is_step_stable(m, ts, substeps));
  DcMotor<double> motor(m, substeps);
  const double a = m.first_order_a_per_s(), b = m.first_order_b_rad_per_s2_per_v();

  SlidingModeParameters<double> p;
  p.mode = SwitchingGainMode::fixed;
  p.c = 20.0;
  p.rho = 200.0;
  p.estimator.rls.initial_estimate = {a, b};
  p.estimator.rls.initial_covariance = {1e-12, 1e-12};
  p.estimator.rls.covariance_max = {1e-12, 1e-12};
  p.estimator.rls.forgetting = {1.0, 1.0};
  SlidingModeController<double> smc(p);

  const double target = 0.5;
  double v_prev = 0.0, max_disturbance = 0.0;
  std::vector<double> sigma;
  for (int k = 0; k < 10000; ++k) {
    const auto& x = motor.state();
    ControlInput<double> in{{x.angle_rad, x.velocity_rad_per_s}, {target, 0.0, 0.0}, v_prev, ts};
    const double v_cmd = smc.update(in);
    ASSERT_LT(std::abs(v_cmd), m.voltage_limit_v) << "saturation would void the test";
    sigma.push_back(smc.signals().sigma);
    max_disturbance = std::max(max_disturbance, std::abs(a * x.velocity_rad_per_s));
    motor.step(v_cmd, ts);
    v_prev = v_cmd;
  }
  ASSERT_LT(max_disturbance, p.rho) << "ρ must exceed the disturbance bound L";
  const double band = 3.0 * (p.rho + max_disturbance) * ts;
  const double reach_bound_s = std::abs(sigma[0]) / (p.rho - max_disturbance);
  std::size_t reached = sigma.size();
  for (std::size_t k = 0; k < sigma.size(); ++k)
    if (std::abs(sigma[k]) <= band) { reached = k; break; }
  ASSERT_LT(reached, sigma.size()) << "never reached the surface";
  EXPECT_LE(double(reached) * ts, reach_bound_s + ts);
  for (std::size_t k = reached; k < sigma.size(); ++k) ASSERT_LE(std::abs(sigma[k]), band) << "left the band at k = " << k;
  for (std::size_t k = 0; k + 1 < reached; ++k)
    ASSERT_LT(sigma[k + 1] * sigma[k + 1], sigma[k] * sigma[k]) << "V did not decrease at k = " << k;
  // On the surface e₂ = −c e₁: the angle error decays like e^{−c t}.
  EXPECT_LT(std::abs(target - motor.state().angle_rad), 1e-3);
}

TEST(SlidingMode, AdaptiveModeUsesTheSelfTunedRho) {
  SlidingModeParameters<double> p;
  p.mode = SwitchingGainMode::adaptive;
  p.estimator.rls.initial_estimate = {40.0, 1000.0};
  SlidingModeController<double> smc(p);
  ControlInput<double> in;
  in.measurement = {0.0, 3.0};
  in.reference = {0.0, 3.0, 50.0};
  (void)smc.update(in);
  const double d = 50.0 + 40.0 * 3.0;
  EXPECT_DOUBLE_EQ(smc.signals().rho, 1.5 * d + 10.0);
}

// Why a constant load costs the paper law accuracy however good the estimates
// are. SlidingModeController itself runs the QUBE-Servo 2 to θ_d = 1 rad with
// exact estimates (θ̂(0) = (A, B), P(0) = 10⁻¹² and λ = 1, so the RLS does not
// move them); a load τ acts from 2 s. The paper law with the exact load
// d = τ/J in D(k) (an oracle): ω̇_d is the first term of D (Eq. 31) and enters
// nothing else for a set point, so the input's ω̇_d carries d. ρ ≥ 1.5 d then
// makes the discrete-time quasi-sliding motion asymmetric (σ moves by about
// (ρ − d)Ts one way and (ρ + d)Ts the other), which leaves a mean σ ≠ 0, i.e.
// a position offset that shrinks with Ts. The same law with the robust
// estimator's d̂ as equivalent control (load_feedforward) needs no large ρ and
// has no such offset.
struct LoadRun {
  double rms_deg;  // over 4–10 s, the load acting from 2 s
};

LoadRun load_run(double ts, bool feedforward) {
  MotorParameters<double> m;
  DcMotor<double> motor(m, 10);
  SlidingModeParameters<double> p;
  p.mode = SwitchingGainMode::adaptive;
  p.estimator.rls.initial_estimate = {m.first_order_a_per_s(), m.first_order_b_rad_per_s2_per_v()};
  p.estimator.rls.initial_covariance = {1e-12, 1e-12};
  p.estimator.rls.forgetting = {1.0, 1.0};
  if (feedforward) {
    p.estimator.method = EstimatorMethod::robust;
    p.estimator.robust.initial_estimate = {m.first_order_a_per_s(), m.first_order_b_rad_per_s2_per_v(), 0.0};
    p.estimator.robust.prior_covariance = {1e-9, 1e-9, 1e4};
    p.estimator.load_feedforward = true;
    p.estimator.load_in_self_tuning = false;
  }
  SlidingModeController<double> smc(p);
  const int n = int(10.0 / ts + 0.5), k_load = int(2.0 / ts + 0.5), k_from = int(4.0 / ts + 0.5);
  double sum = 0.0, v = 0.0;
  for (int k = 0; k < n; ++k) {
    if (k == k_load) {
      m.load_torque_nm = 0.004;
      motor.set_parameters(m);
    }
    const auto& x = motor.state();
    const double d = !feedforward && k >= k_load ? m.load_torque_nm / m.inertia_kgm2 : 0.0;
    const ControlInput<double> in{{x.angle_rad, x.velocity_rad_per_s}, {1.0, 0.0, d}, v, ts};
    v = std::clamp(smc.update(in), -m.voltage_limit_v, m.voltage_limit_v);
    if (k >= k_from) sum += std::pow((1.0 - x.angle_rad) * 57.29577951308232, 2);
    motor.step(v, ts);
  }
  return {std::sqrt(sum / double(n - k_from))};
}

TEST(SlidingMode, LoadOffsetOfThePaperLawShrinksWithTheSampleTime) {
  const double at_1ms = load_run(1e-3, false).rms_deg;
  const double at_half = load_run(5e-4, false).rms_deg;
  const double at_quarter = load_run(2.5e-4, false).rms_deg;
  EXPECT_GT(at_1ms, 2.0) << "the paper law cannot meet 2° under this load at Ts = 1 ms, even with exact estimates";
  EXPECT_GT(at_1ms / at_half, 1.8) << "offset at least first order in Ts";
  EXPECT_GT(at_half / at_quarter, 1.8);
}

TEST(SlidingMode, LoadAsEquivalentControlRemovesTheOffset) {
  const double rms = load_run(1e-3, true).rms_deg;
  EXPECT_LT(rms, 0.1);
}

}  // namespace
