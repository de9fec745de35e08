// Tests of the stick-slip plant's hybrid exact integration (hybrid_zoh.hpp,
// dc_motor.hpp, docs/model.md §1) against closed forms and invariants:
// stiction holds a torque below τ_s at exactly 0 rad for any duration; the
// breakaway instant from rest at constant voltage is the closed form
// t_b = −(L/R)·ln(1 − (τ_s + τ_load)·R/(k_t·V)) to 1e-9·Ts; the energy
// balance closes across stick-slip to 1e-9 relative; splitting a sample into
// shorter ones changes nothing (the integration is exact, so a missed double
// zero crossing inside one sample would show); and the smooth model
// τ_c·tanh(ω/ω_ε), integrated by fine RK4, converges to the stick-slip one as
// ω_ε → 0 with order 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "dcservo/dc_motor.hpp"

namespace {

using namespace dcservo;

/// The QUBE-Servo 2 with the disk and Coulomb friction of `fraction` of the stall torque at 1 V.
template <typename S>
MotorParameters<S> friction_plant(double coulomb_nm, double static_nm = 0.0, double load_nm = 0.0,
                                  double viscous = 0.0) {
  MotorParameters<S> p = qube_servo_2<S>(Attachment::disk);
  p.coulomb_friction_nm = S(coulomb_nm);
  p.static_friction_nm = S(static_nm);
  p.load_torque_nm = S(load_nm);
  p.viscous_friction_nm_s_per_rad = S(viscous);
  return p;
}

TEST(StickSlip, ATorqueBelowStaticFrictionNeverMovesTheShaft) {
  // k_t V/R − τ_load within ±τ_s: the steady driving torque, and every torque on the way there
  // (the current rises monotonically from 0), stays below τ_s.
  for (double ts : {1e-4, 1e-3, 0.1}) {
    for (double load : {0.0, 2e-3, -2e-3}) {
      const auto p = friction_plant<double>(3e-3, 4e-3, load);
      const double v_max = (4e-3 + load) * p.resistance_ohm / p.torque_constant_nm_per_a;  // torque exactly τ_s
      for (double v : {0.0, 0.5 * v_max, 0.999 * v_max, -0.3}) {
        if (std::abs(p.torque_constant_nm_per_a * v / p.resistance_ohm - load) > 4e-3) continue;
        DcMotor<double> motor(p, 10, Integrator::exact_zoh);
        for (int k = 0; k < 20000; ++k) motor.step(v, ts);
        EXPECT_EQ(motor.state().angle_rad, 0.0) << "Ts " << ts << " load " << load << " v " << v;
        EXPECT_EQ(motor.state().velocity_rad_per_s, 0.0);
        EXPECT_NEAR(motor.state().current_a, v / p.resistance_ohm, 1e-12);
      }
    }
  }
  // Float too.
  const auto pf = friction_plant<float>(3e-3, 4e-3);
  DcMotor<float> motor(pf, 10, Integrator::exact_zoh);
  for (int k = 0; k < 100000; ++k) motor.step(0.7f, 1e-3f);
  EXPECT_EQ(motor.state().angle_rad, 0.0f);
}

/// Steps from rest at constant v until the first event; its time from t = 0.
double breakaway_time(const MotorParameters<double>& p, double v, double ts) {
  DcMotor<double> motor(p, 10, Integrator::exact_zoh);
  for (int k = 0; k < 100000; ++k) {
    motor.step(v, ts);
    if (motor.last_events().count > 0) return double(k) * ts + motor.last_events().time_s[0];
  }
  return -1.0;
}

TEST(StickSlip, BreakawayFromRestAtTheClosedFormInstant) {
  for (double ts : {1e-3, 1e-4, 2e-5}) {
    for (double ratio : {1.0, 1.5, 3.0}) {      // τ_s/τ_c
      for (double load : {0.0, 5e-4, -5e-4}) {
        for (double v : {1.0, 2.5, -4.0}) {
          const double tc = 1e-3, tau_s = ratio * tc;
          const auto p = friction_plant<double>(tc, tau_s, load, 1e-5);
          const double l = p.inductance_h, r = p.resistance_ohm, kt = p.torque_constant_nm_per_a;
          // It breaks away towards the sign of the steady driving torque k_t v/R − τ_load.
          const double threshold = (v > 0 ? tau_s : -tau_s) + load;
          const double t_b = -(l / r) * std::log(1.0 - threshold * r / (kt * v));
          const double t = breakaway_time(p, v, ts);
          EXPECT_NEAR(t, t_b, 1e-9 * ts) << "Ts " << ts << " τ_s/τ_c " << ratio << " load " << load << " v " << v;
        }
      }
    }
  }
  // Float plant: located in double from the float state (from rest within the first sample).
  auto pf = friction_plant<float>(1e-3, 2e-3);
  DcMotor<float> motor(pf, 10, Integrator::exact_zoh);
  motor.step(2.0f, 1e-3f);
  ASSERT_EQ(motor.last_events().count, 1);
  const double l = double(pf.inductance_h), r = double(pf.resistance_ohm), kt = double(pf.torque_constant_nm_per_a);
  const double t_b = -(l / r) * std::log(1.0 - double(pf.static_friction_nm) * r / (kt * 2.0));
  EXPECT_NEAR(motor.last_events().time_s[0], t_b, 1e-9 * 1e-3);
}

/// A voltage that reverses the motor, holds it near zero torque (sticking) and drives it again.
double stick_slip_voltage(int k, double ts) {
  const double t = double(k) * ts;
  return 0.8 * std::sin(2.0 * std::numbers::pi * 2.0 * t) * (std::fmod(t, 0.5) < 0.15 ? 0.3 : 1.0);
}

TEST(StickSlip, EnergyBalanceClosesAcrossStickAndSlip) {
  for (double ts : {1e-3, 2.5e-4}) {
    const auto p = friction_plant<double>(1.5e-3, 2.5e-3, 3e-4, 2e-5);
    DcMotor<double> motor(p, 10, Integrator::exact_zoh);
    int events = 0, sticks = 0;
    double abs_work = 0.0;
    const int n = int(2.0 / ts);
    for (int k = 0; k < n; ++k) {
      motor.step(stick_slip_voltage(k, ts), ts);
      events += motor.last_events().count;
      for (int e = 0; e < motor.last_events().count; ++e) sticks += motor.last_events().mode[e] == FrictionMode::stick;
    }
    if (std::getenv("DCSERVO_TEST_VERBOSE")) std::printf("events %d sticks %d\n", events, sticks);
    ASSERT_GT(sticks, 5) << "the run must stick and slip";
    ASSERT_GT(events, 10);
    const MotorEnergy<double>& e = motor.energy();
    abs_work = e.electrical_j;
    const double residual = e.electrical_j - e.resistive_j - e.friction_j - e.load_j - motor.stored_energy_j();
    EXPECT_LT(std::abs(residual), 1e-9 * std::abs(abs_work)) << "residual " << residual << " of " << abs_work;
    EXPECT_GT(e.friction_j, 0.0);
  }
}

TEST(StickSlip, SplittingTheSampleChangesNothingEvenAcrossADoubleZeroCrossing) {
  // ω slightly positive and falling fast (current negative) while a large positive voltage turns the
  // current around: ω dips below 0 and comes back within one sample, ending positive as it began.
  const auto p = friction_plant<double>(1e-3, 0.0, 0.0, 0.0);
  const MotorState<double> start{0.0, 0.02, -0.4};
  const double ts = 1e-3, v = 5.0;
  DcMotor<double> whole(p, 10, Integrator::exact_zoh);
  whole.reset(start);
  whole.step(v, ts);
  ASSERT_GE(whole.last_events().count, 2) << "the sample holds a reversal and a return";
  ASSERT_GT(whole.state().velocity_rad_per_s, 0.0);
  for (int parts : {2, 7, 64}) {
    DcMotor<double> split(p, 10, Integrator::exact_zoh);
    split.reset(start);
    for (int k = 0; k < parts; ++k) split.step(v, ts / parts);
    EXPECT_NEAR(split.state().angle_rad, whole.state().angle_rad, 1e-12) << parts;
    EXPECT_NEAR(split.state().velocity_rad_per_s, whole.state().velocity_rad_per_s, 1e-9) << parts;
    EXPECT_NEAR(split.state().current_a, whole.state().current_a, 1e-12) << parts;
  }
  // A long run with stick and slip: one sample of Ts against eight of Ts/8.
  const auto q = friction_plant<double>(1.5e-3, 2.5e-3, 3e-4, 2e-5);
  DcMotor<double> coarse(q, 10, Integrator::exact_zoh), fine(q, 10, Integrator::exact_zoh);
  for (int k = 0; k < 2000; ++k) {
    const double u = stick_slip_voltage(k, ts);
    coarse.step(u, ts);
    for (int m = 0; m < 8; ++m) fine.step(u, ts / 8);
  }
  EXPECT_NEAR(coarse.state().angle_rad, fine.state().angle_rad, 1e-9 * (1.0 + std::abs(fine.state().angle_rad)));
  EXPECT_NEAR(coarse.state().velocity_rad_per_s, fine.state().velocity_rad_per_s, 1e-8);
}

TEST(StickSlip, ASampleWithoutEventsNeverDipsToZeroInside) {
  // A chattering voltage (±V flipping every sample, as a sliding-mode law gives near rest) turns ω̇
  // around inside most samples. The plant excludes a zero there by a bound on the minimum of s·ω,
  // without exponentials; that bound must never hide one. Every sliding sample that reports no event
  // is checked on the closed form: s·ω > 0 at every zero of ω̇ inside the sample and at its end.
  const auto p = friction_plant<double>(1e-3, 0.0, 0.0, 1e-5);
  const double ts = 1e-3;
  DcMotor<double> motor(p, 10, Integrator::exact_zoh);
  int with_minimum = 0, events = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = double(k) * ts;
    const double v = (k % 2 ? 1.0 : -1.0) * (0.2 + 0.6 * std::abs(std::sin(3.0 * t))) + 0.4 * std::sin(5.0 * t);
    const MotorState<double> before = motor.state();
    motor.step(v, ts);
    events += motor.last_events().count;
    if (motor.last_events().count != 0 || before.velocity_rad_per_s == 0.0) continue;
    const double s = before.velocity_rad_per_s > 0.0 ? 1.0 : -1.0;
    const FrictionMode mode = s > 0.0 ? FrictionMode::slide_positive : FrictionMode::slide_negative;
    const AffineFlow2 flow(mode_generator(p, mode), before.velocity_rad_per_s, before.current_a, v);
    std::array<double, 8> extrema{};
    const int n = flow.extrema(ts, extrema);
    for (int e = 0; e < n; ++e) ASSERT_GT(s * flow.velocity(extrema[std::size_t(e)]), 0.0) << "sample " << k;
    ASSERT_GT(s * flow.velocity(ts), 0.0) << "sample " << k;
    with_minimum += n > 0;
  }
  if (std::getenv("DCSERVO_TEST_VERBOSE")) std::printf("minimum inside %d, events %d\n", with_minimum, events);
  EXPECT_GT(with_minimum, 1000) << "the run exercises the exclusion";
  EXPECT_GT(events, 100) << "and the located zeros";
}

TEST(StickSlip, SmoothFrictionConvergesToStickSlipWithOrderOne) {
  // τ_s = τ_c (the limit of tanh). Error: max over the samples of |θ_smooth − θ_stick-slip|, with RK4
  // fine enough (r·h ≤ 0.05) that the integration error is far below the model difference.
  const double ts = 1e-3;
  const int n = 600;
  auto reference = friction_plant<double>(1.5e-3);
  DcMotor<double> exact(reference, 10, Integrator::exact_zoh);
  std::vector<double> truth(n);
  for (int k = 0; k < n; ++k) {
    exact.step(stick_slip_voltage(k, ts), ts);
    truth[k] = exact.state().angle_rad;
  }
  auto error = [&](double omega_eps) {
    auto p = reference;
    p.friction_model = FrictionModel::smooth;
    p.coulomb_smoothing_rad_per_s = omega_eps;
    const int substeps = int(std::ceil(p.stiffest_rate_per_s() * ts / 0.05));
    DcMotor<double> smooth(p, substeps, Integrator::rk4);
    double worst = 0.0;
    for (int k = 0; k < n; ++k) {
      smooth.step(stick_slip_voltage(k, ts), ts);
      worst = std::max(worst, std::abs(smooth.state().angle_rad - truth[k]));
    }
    return worst;
  };
  const double e1 = error(1e-1), e2 = error(1e-2), e3 = error(1e-3);
  const double order12 = std::log10(e1 / e2), order23 = std::log10(e2 / e3);
  if (std::getenv("DCSERVO_TEST_VERBOSE"))
    std::printf("errors %.3e %.3e %.3e, orders %.3f %.3f\n", e1, e2, e3, order12, order23);
  double scale = 0.0;
  for (double x : truth) scale = std::max(scale, std::abs(x));
  if (std::getenv("DCSERVO_TEST_VERBOSE")) std::printf("angle scale %.3e\n", scale);
  EXPECT_LT(e3, 0.01 * scale) << "ω_ε = 1e-3 within 1 % of the run's angle scale";
  EXPECT_NEAR(order23, 1.0, 0.2);
  EXPECT_NEAR(order12, 1.0, 0.3);
}

TEST(StickSlip, Rk4CrossCheckAgreesWithTheExactPlantToFirstOrderInTheStep) {
  // RK4 of the stick-slip plant keeps the mode of each substep's start: first order at the events.
  const double ts = 1e-3;
  const auto p = friction_plant<double>(1.5e-3, 2.5e-3, 3e-4, 2e-5);
  DcMotor<double> exact(p, 10, Integrator::exact_zoh);
  DcMotor<double> coarse(p, 100, Integrator::rk4), fine(p, 1000, Integrator::rk4);
  for (int k = 0; k < 1000; ++k) {
    const double u = stick_slip_voltage(k, ts);
    exact.step(u, ts);
    coarse.step(u, ts);
    fine.step(u, ts);
  }
  const double e_coarse = std::abs(coarse.state().angle_rad - exact.state().angle_rad);
  const double e_fine = std::abs(fine.state().angle_rad - exact.state().angle_rad);
  EXPECT_LT(e_fine, e_coarse);
  EXPECT_LT(e_fine, 1e-3 * std::abs(exact.state().angle_rad) + 1e-6);
}

TEST(StickSlip, ZeroFrictionIsTheLinearPlantBitForBit) {
  auto p = qube_servo_2<double>(Attachment::disk);
  DcMotor<double> a(p, 10, Integrator::exact_zoh);
  p.friction_model = FrictionModel::smooth;
  DcMotor<double> b(p, 10, Integrator::exact_zoh);
  for (int k = 0; k < 500; ++k) {
    a.step(stick_slip_voltage(k, 1e-3), 1e-3);
    b.step(stick_slip_voltage(k, 1e-3), 1e-3);
  }
  EXPECT_TRUE(a.zoh_coefficients().ok);
  EXPECT_EQ(a.state().angle_rad, b.state().angle_rad);
  EXPECT_EQ(a.energy().electrical_j, b.energy().electrical_j);
}

}  // namespace

// halley_event on closed forms with known roots: the returned end is escaped (g ≥ 0), within tol
// of the root, and near a simple root the steps converge at order three, so a sample-wide bracket
// closes to 1e-12 in a handful of evaluations (Newton squaring its error would need more).
TEST(EventSearch, HalleyClosesOnKnownRootsInFewEvaluations) {
  struct Case {
    double lo, hi, root;
    double (*g)(double);
    double (*dg)(double);
    double (*d2g)(double);
  };
  const Case cases[] = {
      {0.0, 1.0, std::log(2.0), [](double t) { return std::exp(t) - 2.0; }, [](double t) { return std::exp(t); },
       [](double t) { return std::exp(t); }},
      // ω(t) of a slide decaying through zero: 1 − 3 (1 − e^{−t/0.4}), root at 0.4 ln 1.5
      {0.0, 1.0, 0.4 * std::log(1.5), [](double t) { return -(1.0 - 3.0 * (1.0 - std::exp(-t / 0.4))); },
       [](double t) { return 3.0 / 0.4 * std::exp(-t / 0.4); },
       [](double t) { return -3.0 / 0.16 * std::exp(-t / 0.4); }},
  };
  const double tol = 1e-12;
  for (const Case& c : cases) {
    int evaluations = 0;
    auto eval = [&](double t, double& g, double& dg, double& d2g) {
      ++evaluations;
      g = c.g(t);
      dg = c.dg(t);
      d2g = c.d2g(t);
    };
    const double t = halley_event(eval, c.lo, c.hi, c.g(c.lo), c.g(c.hi), tol);
    EXPECT_GE(c.g(t), 0.0);
    EXPECT_NEAR(t, c.root, tol);
    EXPECT_LE(evaluations, 5) << "root " << c.root;
  }
}
