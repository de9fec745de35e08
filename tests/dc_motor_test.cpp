// Tests of dcservo/dc_motor.hpp: the plant against analytic solutions, RK4's
// order of convergence, the energy balance, the stability bound of the
// electrical pole, and continuity across a parameter change. Float and double.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/dc_motor.hpp"

namespace dcservo {
namespace {

template <typename Scalar>
class DcMotorTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DcMotorTest, Scalars);

// Loose tolerances for float, tight for double: the same physics, different epsilon.
template <typename Scalar>
constexpr double tol(double for_double, double for_float) {
  return sizeof(Scalar) == sizeof(double) ? for_double : for_float;
}

// With L → 0 the plant is the paper's first-order model ω̇ + Aω = Bv (Eq. 3–4), whose
// step response from rest is ω(t) = (B/A)·v·(1 − e^{−At}).
TYPED_TEST(DcMotorTest, TinyInductanceFollowsFirstOrderModel) {
  using S = TypeParam;
  MotorParameters<S> p = qube_servo_2<S>(Attachment::disk);
  p.inductance_h = S(1e-6);  // electrical time constant 0.12 µs, mechanical 0.1 s
  const double ts = 1e-3;
  const int substeps = 2 * DcMotor<S>::min_stable_substeps(p, ts);
  ASSERT_TRUE(DcMotor<S>::is_step_stable(p, ts, substeps));
  DcMotor<S> motor(p, substeps, Integrator::rk4);
  const double a = double(p.first_order_a_per_s()), b = double(p.first_order_b_rad_per_s2_per_v());
  const double v = 2.0;
  const double omega_ss = b / a * v;
  double theta_expected = 0.0;
  for (int k = 1; k <= 200; ++k) {
    motor.step(S(v), S(ts));
    const double t = k * ts;
    const double omega_expected = omega_ss * (1.0 - std::exp(-a * t));
    theta_expected = omega_ss * (t - (1.0 - std::exp(-a * t)) / a);
    ASSERT_NEAR(double(motor.state().velocity_rad_per_s), omega_expected, tol<S>(2e-5, 2e-3) * omega_ss)
        << "t = " << t;
    // The current is the quasi-static (v − k_m ω)/R of the first-order model.
    ASSERT_NEAR(double(motor.state().current_a), (v - 0.042 * omega_expected) / 8.4,
                tol<S>(2e-5, 2e-3) * omega_ss * 0.042 / 8.4)
        << "t = " << t;
  }
  EXPECT_NEAR(double(motor.state().angle_rad), theta_expected, tol<S>(1e-5, 1e-3) * theta_expected);
}

// Without friction or load the motor settles at ω = V/k_m with zero current.
TYPED_TEST(DcMotorTest, SteadyStateSpeedIsVoltageOverBackEmfConstant) {
  using S = TypeParam;
  const MotorParameters<S> p = qube_servo_2<S>(Attachment::none);  // 1/A = 22 ms
  DcMotor<S> motor(p, 10, Integrator::rk4);
  const double v = 3.0;
  for (int k = 0; k < 1000; ++k) motor.step(S(v), S(1e-3));  // 1 s = 45 time constants
  EXPECT_NEAR(double(motor.state().velocity_rad_per_s), v / 0.042, tol<S>(1e-8, 1e-4) * (v / 0.042));
  EXPECT_NEAR(double(motor.state().current_a), 0.0, tol<S>(1e-9, 1e-5));
}

// Classical RK4 has global error O(h⁴): halving h divides the error by ≈ 16.
// The reference is the same integrator with 64 times finer steps.
TEST(DcMotorConvergence, Rk4IsFourthOrder) {
  MotorParameters<double> p = qube_servo_2<double>(Attachment::none);
  p.viscous_friction_nm_s_per_rad = 1e-6;
  p.coulomb_friction_nm = 1e-4;
  p.friction_model = FrictionModel::smooth;
  p.coulomb_smoothing_rad_per_s = 1.0;  // smooth enough not to dominate the error
  p.load_torque_nm = 1e-3;
  const double ts = 1e-3;
  auto run = [&](int substeps) {
    DcMotor<double> motor(p, substeps, Integrator::rk4);
    for (int k = 0; k < 20; ++k) motor.step(k < 10 ? 4.0 : -3.0, ts);  // a voltage reversal inside the run
    return motor.state();
  };
  const MotorState<double> ref = run(4096);
  auto error = [&](int substeps) {
    const MotorState<double> s = run(substeps);
    // Weighted so that each state counts on its own scale.
    return std::abs(s.current_a - ref.current_a) / 0.5 + std::abs(s.velocity_rad_per_s - ref.velocity_rad_per_s) / 100.0 +
           std::abs(s.angle_rad - ref.angle_rad) / 1.0;
  };
  // (R/L)·h = 0.45, 0.23, 0.11: inside the asymptotic range of the electrical pole.
  const double e16 = error(16), e32 = error(32), e64 = error(64);
  ASSERT_GT(e64, 1e-13) << "errors too close to round-off to measure an order";
  EXPECT_NEAR(e16 / e32, 16.0, 2.5) << "e16 = " << e16 << ", e32 = " << e32;
  EXPECT_NEAR(e32 / e64, 16.0, 1.5) << "e32 = " << e32 << ", e64 = " << e64;
}

// Electrical energy in = resistive loss + friction loss + load work + Δ(½Jω²) + Δ(½Li²).
// The energies are integrated with the state by the same RK4 stages, so the balance
// holds up to RK4's truncation error: tight at the default 10 substeps, and
// shrinking by about 2⁴ when h halves (a missing term would not shrink).
template <typename S>
double energy_balance_residual(int substeps, MotorEnergy<S>* energy_out = nullptr) {
  MotorParameters<S> p = qube_servo_2<S>(Attachment::disk);
  p.viscous_friction_nm_s_per_rad = S(2e-5);
  p.coulomb_friction_nm = S(1e-3);
  p.friction_model = FrictionModel::smooth;
  p.coulomb_smoothing_rad_per_s = S(0.05);
  p.load_torque_nm = S(2e-3);
  DcMotor<S> motor(p, substeps, Integrator::rk4);
  motor.reset({S(0), S(0), S(0)});
  const double stored0 = double(motor.stored_energy_j());
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    motor.step(S(1.0 + 4.0 * std::sin(2.0 * 3.141592653589793 * 2.0 * t)), S(1e-3));  // reverses the motor
  }
  const auto& e = motor.energy();
  if (energy_out) *energy_out = e;
  const double stored = double(motor.stored_energy_j()) - stored0;
  const double out = double(e.resistive_j) + double(e.friction_j) + double(e.load_j) + stored;
  return std::abs(double(e.electrical_j) - out) / double(e.electrical_j);
}

TYPED_TEST(DcMotorTest, EnergyBalanceWithFrictionAndLoad) {
  using S = TypeParam;
  MotorEnergy<S> e;
  const double residual = energy_balance_residual<S>(10, &e);
  EXPECT_GT(double(e.resistive_j), 0.0);
  EXPECT_GT(double(e.friction_j), 0.0);
  EXPECT_GT(double(e.load_j), 0.0);  // the load opposes positive motion and the mean speed is positive
  EXPECT_GT(double(e.electrical_j), 0.1);
  EXPECT_LT(residual, tol<S>(1e-6, 2e-4)) << "electrical " << double(e.electrical_j) << " resistive "
                                          << double(e.resistive_j) << " friction " << double(e.friction_j)
                                          << " load " << double(e.load_j);
}

TEST(DcMotorEnergy, BalanceResidualIsTruncationError) {
  const double r10 = energy_balance_residual<double>(10), r20 = energy_balance_residual<double>(20);
  EXPECT_LT(r20, r10 / 8.0) << "r10 = " << r10 << ", r20 = " << r20;
  EXPECT_LT(energy_balance_residual<double>(80), 1e-9);
}

// The balance also holds from a non-zero initial state, where the stored energy decreases.
TEST(DcMotorEnergy, BalanceFromSpinningStart) {
  MotorParameters<double> p = qube_servo_2<double>(Attachment::none);
  p.viscous_friction_nm_s_per_rad = 1e-5;
  DcMotor<double> motor(p, 20, Integrator::rk4);
  motor.reset({0.0, 100.0, 0.3});
  const double stored0 = motor.stored_energy_j();
  for (int k = 0; k < 500; ++k) motor.step(0.0, 1e-3);  // coasting with shorted terminals
  const auto& e = motor.energy();
  EXPECT_DOUBLE_EQ(e.electrical_j, 0.0);
  EXPECT_LT(motor.stored_energy_j(), 0.01 * stored0);
  EXPECT_NEAR(e.resistive_j + e.friction_j + (motor.stored_energy_j() - stored0), 0.0, 3e-5 * stored0);
}

TYPED_TEST(DcMotorTest, StepStabilityBound) {
  using S = TypeParam;
  const MotorParameters<S> p = qube_servo_2<S>();
  // R/L = 7241 1/s; Ts = 1 ms: (R/L)·Ts = 7.24, so at least 3 substeps (7.24/3 = 2.41 ≤ 2.5).
  EXPECT_EQ(DcMotor<S>::min_stable_substeps(p, 1e-3), 3);
  EXPECT_FALSE(DcMotor<S>::is_step_stable(p, 1e-3, 2));
  EXPECT_TRUE(DcMotor<S>::is_step_stable(p, 1e-3, 3));
  EXPECT_FALSE(DcMotor<S>::is_step_stable(p, 1e-3, 0));
  for (double ts : {1e-4, 1e-3, 5e-3, 2e-2}) {
    const int n = DcMotor<S>::min_stable_substeps(p, ts);
    EXPECT_GE(n, 1);
    for (int s = 1; s < 4 * n + 4; ++s)
      EXPECT_EQ(DcMotor<S>::is_step_stable(p, ts, s), s >= n) << "Ts = " << ts << ", substeps = " << s;
    EXPECT_LE(double(p.electrical_pole_per_s()) * ts / n, kMaxStableElectricalStep);
  }
}

// The bound is meaningful: below it the electrical mode grows, at it the mode decays.
TEST(DcMotorStability, RefusedStepActuallyDiverges) {
  MotorParameters<double> p = qube_servo_2<double>();
  p.inductance_h = 8.4 / 3200.0;  // R/L = 3200: (R/L)·Ts = 3.2 (RK4 limit ≈ 2.785)
  ASSERT_FALSE(DcMotor<double>::is_step_stable(p, 1e-3, 1));
  ASSERT_EQ(DcMotor<double>::min_stable_substeps(p, 1e-3), 2);
  DcMotor<double> unstable(p, 1, Integrator::rk4), stable(p, 2, Integrator::rk4);
  unstable.reset({0.0, 0.0, 0.1});
  stable.reset({0.0, 0.0, 0.1});
  for (int k = 0; k < 100; ++k) {
    unstable.step(0.0, 1e-3);
    stable.step(0.0, 1e-3);
  }
  EXPECT_GT(std::abs(unstable.state().current_a), 1.0);
  EXPECT_LT(std::abs(stable.state().current_a), 1e-3);
}

// A parameter change (added inertia, load) keeps θ, ω, i and the energies continuous;
// only the acceleration changes, by the inertia ratio.
TYPED_TEST(DcMotorTest, ParameterChangeKeepsStateContinuous) {
  using S = TypeParam;
  const MotorParameters<S> light = qube_servo_2<S>(Attachment::none);
  DcMotor<S> motor(light, 10, Integrator::rk4);
  for (int k = 0; k < 30; ++k) motor.step(S(3), S(1e-3));
  const MotorState<S> before = motor.state();
  const MotorEnergy<S> energy_before = motor.energy();
  const MotorParameters<S> heavy = qube_servo_2<S>(Attachment::disk);
  motor.set_parameters(heavy);
  EXPECT_EQ(motor.state().angle_rad, before.angle_rad);
  EXPECT_EQ(motor.state().velocity_rad_per_s, before.velocity_rad_per_s);
  EXPECT_EQ(motor.state().current_a, before.current_a);
  EXPECT_EQ(motor.energy().electrical_j, energy_before.electrical_j);
  EXPECT_EQ(motor.parameters().inertia_kgm2, heavy.inertia_kgm2);

  // One tiny period: Δω ≈ (k_t i − ...)/J·h with the new J.
  DcMotor<S> reference(light, 10, Integrator::rk4);
  reference.reset(before);
  const double h = 1e-6;
  motor.step(S(3), S(h));
  reference.step(S(3), S(h));
  const double dw_heavy = double(motor.state().velocity_rad_per_s) - double(before.velocity_rad_per_s);
  const double dw_light = double(reference.state().velocity_rad_per_s) - double(before.velocity_rad_per_s);
  if constexpr (sizeof(S) == sizeof(double)) {
    EXPECT_NEAR(dw_heavy / dw_light, double(light.inertia_kgm2) / double(heavy.inertia_kgm2), 1e-4);
  }
  EXPECT_NEAR(double(motor.state().velocity_rad_per_s), double(before.velocity_rad_per_s),
              1e-3 * std::abs(double(before.velocity_rad_per_s)));
}

TYPED_TEST(DcMotorTest, ExplicitConstructorKeepsSettings) {
  using S = TypeParam;
  DcMotor<S> motor(qube_servo_2<S>(), 7, Integrator::rk4);
  EXPECT_EQ(motor.substeps(), 7);
  EXPECT_EQ(motor.integrator(), Integrator::rk4);
  DcMotor<S> clamped(qube_servo_2<S>(), 0, Integrator::rk4);
  EXPECT_EQ(clamped.substeps(), 1);
}

TEST(MotorParameters, FirstOrderModelOfThePreset) {
  // docs/model.md §1: A ≈ 45.1, B ≈ 1074.6 without attachment; A ≈ 10.02, B ≈ 238.6 with the disk.
  const auto none = qube_servo_2<double>(Attachment::none);
  const auto disk = qube_servo_2<double>(Attachment::disk);
  EXPECT_NEAR(none.first_order_a_per_s(), 45.1, 0.1);
  EXPECT_NEAR(none.first_order_b_rad_per_s2_per_v(), 1074.6, 0.5);
  EXPECT_NEAR(disk.first_order_a_per_s(), 10.02, 0.01);
  EXPECT_NEAR(disk.first_order_b_rad_per_s2_per_v(), 238.6, 0.1);
  EXPECT_TRUE(none.is_valid());
  auto bad = none;
  bad.inductance_h = 0.0;
  EXPECT_FALSE(bad.is_valid());
  bad = none;
  bad.coulomb_friction_nm = -1.0;
  EXPECT_FALSE(bad.is_valid());
  bad = none;
  bad.resistance_ohm = std::nan("");
  EXPECT_FALSE(bad.is_valid());
}

// Smooth Coulomb friction is stiff near ω = 0 (slope τ_c/ω_ε): the stability
// bound must see it, and a motor at rest with 0 V must then stay at rest.
TEST(DcMotorStability, CoulombFrictionStiffnessIsPartOfTheBound) {
  auto p = qube_servo_2<double>(Attachment::none);
  p.coulomb_friction_nm = 1e-3;  // τ_c/(J ω_ε) ≈ 2.2e5 1/s, far above R/L ≈ 7.2e3 1/s
  p.friction_model = FrictionModel::smooth;
  EXPECT_GT(p.stiffest_rate_per_s(), p.electrical_pole_per_s());
  EXPECT_FALSE(DcMotor<double>::is_step_stable(p, 1e-3, 10));
  const int needed = DcMotor<double>::min_stable_substeps(p, 1e-3);
  ASSERT_TRUE(DcMotor<double>::is_step_stable(p, 1e-3, needed));
  EXPECT_FALSE(DcMotor<double>::is_step_stable(p, 1e-3, needed - 1));
  auto settle = [&](int substeps) {
    DcMotor<double> m(p, substeps, Integrator::rk4);
    MotorState<double> start;
    start.velocity_rad_per_s = 0.05;
    m.reset(start);
    for (int k = 0; k < 2000; ++k) m.step(0.0, 1e-3);
    return std::abs(m.state().velocity_rad_per_s);
  };
  EXPECT_LT(settle(needed), 1e-6) << "friction must stop the motor";
  EXPECT_GT(settle(10), 1e-4) << "with 10 substeps RK4 oscillates around ω = 0 (the refused case)";
}

}  // namespace
}  // namespace dcservo
