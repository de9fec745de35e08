// Tests of the driver's current limit as modes of the hybrid plant
// (current_limit.hpp, dc_motor.hpp, docs/model.md §1) against closed forms
// and invariants: a stalled rotor reaches I_max at the instant of the RL closed
// form t* = −(L/R)·ln(1 − R I_max/V) to 1e-9·Ts, with the electrical energy of
// that closed form; a held shaft accelerates by the constant-torque closed form
// and the hold ends where the back-EMF meets the command; |i| ≤ I_max at every
// sample and every sub-sample point while the energy balance closes to 1e-9
// relative across stick-slip and holds; splitting samples changes nothing
// (the integration is exact); RK4 converges to the exact solution; and a limit
// never reached, or none, leaves the plant as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "dcservo/dc_motor.hpp"

namespace {

using namespace dcservo;

MotorParameters<double> plant(double coulomb_nm = 0.0, double static_nm = 0.0, double viscous = 1e-5) {
  MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  p.coulomb_friction_nm = coulomb_nm;
  p.static_friction_nm = static_nm;
  p.viscous_friction_nm_s_per_rad = viscous;
  return p;
}

double stored(const DcMotor<double>& m) { return m.stored_energy_j(); }

TEST(CurrentLimit, AStalledRotorReachesTheLimitAtTheClosedFormInstant) {
  // Static friction far above k_t V/R: ω ≡ 0, so i(t) = (V/R)(1 − e^{−Rt/L}) until it meets I_max.
  const auto p = plant(0.0, 10.0);
  const double v = 10.0, limit = 0.5, ts = 1e-3;
  const double r = p.resistance_ohm, l = p.inductance_h;
  const double t_star = -(l / r) * std::log(1.0 - r * limit / v);
  ASSERT_LT(t_star, ts);
  DcMotor<double> motor(p, 10, Integrator::exact_zoh);
  motor.set_current_limit(limit);
  motor.step(v, ts);
  ASSERT_EQ(motor.last_events().count, 1);
  EXPECT_NEAR(motor.last_events().time_s[0], t_star, 1e-9 * ts);
  EXPECT_EQ(motor.last_events().current_held[0], 1);
  EXPECT_EQ(motor.state().current_a, limit);
  EXPECT_EQ(motor.state().angle_rad, 0.0);
  EXPECT_TRUE(motor.last_step_current_limited());
  // ∫₀^{t*} V i dt = V(V t*/R − L I/R); held: v_a = R I, so R I²(Ts − t*).
  const double electrical = v * (v * t_star / r - l * limit / r) + r * limit * limit * (ts - t_star);
  EXPECT_NEAR(motor.energy().electrical_j, electrical, 1e-12 * electrical);
  const double terminal = (v * t_star + r * limit * (ts - t_star)) / ts;
  EXPECT_NEAR(motor.last_terminal_voltage_v(), terminal, 1e-12 * terminal);
  // It stays held: the next sample is one piece at R·I_max.
  motor.step(v, ts);
  EXPECT_EQ(motor.last_events().count, 0);
  EXPECT_EQ(motor.state().current_a, limit);
  EXPECT_NEAR(motor.last_terminal_voltage_v(), r * limit, 1e-12);
}

TEST(CurrentLimit, AHeldShaftAcceleratesByTheConstantTorqueClosedFormUntilTheBackEmfMeetsTheCommand) {
  const auto p = plant(0.0, 0.0, 1e-5);
  const double v = 10.0, limit = 0.3, ts = 1e-3;
  const double beta = p.viscous_friction_nm_s_per_rad / p.inertia_kgm2;
  const double w_inf = p.torque_constant_nm_per_a * limit / p.viscous_friction_nm_s_per_rad;
  const double w_release = (v - p.resistance_ohm * limit) / p.backemf_constant_v_s_per_rad;
  ASSERT_LT(w_release, w_inf);
  const double t_release = -std::log((w_release - w_inf) / (0.0 - w_inf)) / beta;
  DcMotor<double> motor(p, 10, Integrator::exact_zoh);
  motor.set_current_limit(limit);
  motor.reset({0.0, 0.0, limit});  // at the limit, the command pushing outward: held from t = 0
  double released_at = -1.0;
  for (int k = 0; released_at < 0.0 && k < 10000; ++k) {
    motor.step(v, ts);
    if (motor.last_events().count > 0) {
      released_at = k * ts + motor.last_events().time_s[0];
      EXPECT_EQ(motor.last_events().current_held[0], 0);
      break;
    }
    const double t = (k + 1) * ts;
    const double w = w_inf * (1.0 - std::exp(-beta * t));
    EXPECT_NEAR(motor.state().velocity_rad_per_s, w, 1e-11 * w_inf) << "t " << t;
    EXPECT_NEAR(motor.state().angle_rad, w_inf * t + w_inf * std::expm1(-beta * t) / beta, 1e-10 * w_inf)
        << "t " << t;
    EXPECT_EQ(motor.state().current_a, limit);
  }
  EXPECT_NEAR(released_at, t_release, 1e-9 * ts);
}

TEST(CurrentLimit, TheCurrentNeverExceedsTheLimitAndTheEnergyBalanceCloses) {
  // Stick-slip friction, a load, a command that reverses and jumps: holds at +I and −I,
  // releases, sticks and breakaways, every one located inside samples.
  auto p = plant(2e-3, 3e-3, 2e-5);
  p.load_torque_nm = 1e-3;
  const double limit = 0.25, ts = 1e-3;
  for (int split : {1, 8}) {
    DcMotor<double> motor(p, 10, Integrator::exact_zoh, EnergyTerms::all);
    DcMotor<double> coarse(p, 10, Integrator::exact_zoh, EnergyTerms::all);
    motor.set_current_limit(limit);
    coarse.set_current_limit(limit);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> pick(-10.0, 10.0);
    int held_up = 0, held_down = 0, sticks = 0, limited = 0;
    double v = 0.0;
    for (int k = 0; k < 6000; ++k) {
      if (k % 40 == 0) v = k % 120 == 0 ? 0.05 * pick(rng) : pick(rng);  // a third of them stick
      for (int n = 0; n < split; ++n) {
        motor.step(v, ts / split);
        ASSERT_LE(std::abs(motor.state().current_a), limit * (1.0 + 1e-13)) << "k " << k;
        for (int e = 0; e < motor.last_events().count; ++e) {
          held_up += motor.last_events().current_held[e] == 1;
          held_down += motor.last_events().current_held[e] == -1;
          sticks += motor.last_events().mode[e] == FrictionMode::stick;
        }
        limited += motor.last_step_current_limited();
      }
      coarse.step(v, ts);
      if (split > 1) {
        ASSERT_NEAR(motor.state().angle_rad, coarse.state().angle_rad, 1e-9 * (1.0 + std::abs(coarse.state().angle_rad)))
            << "k " << k;
        ASSERT_NEAR(motor.state().current_a, coarse.state().current_a, 1e-9) << "k " << k;
      }
    }
    EXPECT_GT(held_up, 10);
    EXPECT_GT(held_down, 10);
    EXPECT_GT(sticks, 0);
    EXPECT_GT(limited, 1000);
    const auto& e = motor.energy();
    const double balance = e.electrical_j - (e.resistive_j + e.friction_j + e.load_j + stored(motor));
    EXPECT_NEAR(balance, 0.0, 1e-9 * e.resistive_j) << "split " << split;
  }
}

TEST(CurrentLimit, Rk4ConvergesToTheExactSolution) {
  const auto p = plant(0.0, 0.0, 1e-5);
  const double limit = 0.25, ts = 1e-3;
  auto run = [&](Integrator integrator, int substeps) {
    DcMotor<double> motor(p, substeps, integrator, EnergyTerms::all);
    motor.set_current_limit(limit);
    for (int k = 0; k < 400; ++k) motor.step(k < 150 ? 8.0 : -8.0, ts);
    return motor.state().angle_rad;
  };
  const double exact = run(Integrator::exact_zoh, 1);
  double previous = std::numeric_limits<double>::infinity();
  for (int substeps : {10, 100, 1000}) {
    const double error = std::abs(run(Integrator::rk4, substeps) - exact);
    EXPECT_LT(error, previous / 5.0) << "substeps " << substeps;
    previous = error;
  }
  EXPECT_LT(previous, 1e-4 * std::abs(exact));
}

TEST(CurrentLimit, ALimitNeverReachedOrNoneLeavesThePlantAsItWas) {
  const auto p = plant(2e-3, 3e-3);
  DcMotor<double> free_motor(p, 10, Integrator::exact_zoh), unlimited(p, 10, Integrator::exact_zoh),
      high(p, 10, Integrator::exact_zoh);
  unlimited.set_current_limit(std::numeric_limits<double>::infinity());
  high.set_current_limit(100.0);
  for (int k = 0; k < 3000; ++k) {
    const double v = k % 500 < 250 ? 6.0 : -6.0;
    free_motor.step(v, 1e-3);
    unlimited.step(v, 1e-3);
    high.step(v, 1e-3);
    ASSERT_EQ(unlimited.state().angle_rad, free_motor.state().angle_rad);
    ASSERT_EQ(unlimited.state().current_a, free_motor.state().current_a);
    ASSERT_NEAR(high.state().angle_rad, free_motor.state().angle_rad, 1e-12 * (1.0 + std::abs(free_motor.state().angle_rad)));
    ASSERT_FALSE(high.last_step_current_limited());
    ASSERT_EQ(high.last_terminal_voltage_v(), v);
  }
}

}  // namespace
