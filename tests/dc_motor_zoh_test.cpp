// Exact zero-order-hold integration of the linear plant (dc_motor.hpp,
// Integrator::exact_zoh) against RK4, and the matrix exponential behind it;
// steps that alternate two periods (a driver's delay) keep the other period's
// coefficients and give bit for bit what preparing each period anew gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dcservo/dc_motor.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/matrix_exponential.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace dcservo {
namespace {

TEST(MatrixExponential, MatchesClosedFormsAndIdentities) {
  // Rotation generator: e^{[0 −w; w 0]} = [cos w, −sin w; sin w, cos w].
  const double w = 3.0;
  const auto rot = matrix_exponential<2>({{{0.0, -w}, {w, 0.0}}});
  ASSERT_TRUE(rot.ok);
  EXPECT_NEAR(rot.value[0][0], std::cos(w), 1e-14);
  EXPECT_NEAR(rot.value[0][1], -std::sin(w), 1e-14);
  EXPECT_NEAR(rot.value[1][0], std::sin(w), 1e-14);
  // Nilpotent: e^{[0 a; 0 0]} = [1 a; 0 1] exactly.
  const auto nil = matrix_exponential<2>({{{0.0, 5.0}, {0.0, 0.0}}});
  ASSERT_TRUE(nil.ok);
  EXPECT_NEAR(nil.value[0][1], 5.0, 1e-13);
  EXPECT_NEAR(nil.value[1][0], 0.0, 1e-15);
  // Stiff diagonal (the electrical pole over one period): e^{−7.24}.
  const auto stiff = matrix_exponential<2>({{{-7.24, 0.0}, {0.0, 1.0}}});
  ASSERT_TRUE(stiff.ok);
  EXPECT_NEAR(stiff.value[0][0] / std::exp(-7.24), 1.0, 1e-13);
  EXPECT_NEAR(stiff.value[1][1] / std::exp(1.0), 1.0, 1e-14);
  // e^{M} e^{−M} = I for a non-normal M.
  const SquareMatrix<3> m{{{-2.0, 1.5, 0.3}, {0.1, -4.0, 0.7}, {0.0, 2.0, -0.5}}};
  SquareMatrix<3> minus{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) minus[r][c] = -m[r][c];
  const auto a = matrix_exponential(m), b = matrix_exponential(minus);
  ASSERT_TRUE(a.ok && b.ok);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += a.value[r][k] * b.value[k][c];
      EXPECT_NEAR(s, r == c ? 1.0 : 0.0, 1e-12);
    }
  // Non-finite input is reported, not propagated.
  EXPECT_FALSE((matrix_exponential<2>({{{NAN, 0.0}, {0.0, 0.0}}}).ok));
}

MotorParameters<double> lossy_motor() {
  auto p = qube_servo_2<double>(Attachment::disk);
  p.viscous_friction_nm_s_per_rad = 2e-6;
  p.load_torque_nm = 1e-3;
  return p;
}

double voltage_profile(int k) { return k < 300 ? 4.0 : (k < 600 ? -2.5 : 1.0 + 0.002 * k); }

TEST(DcMotorZoh, OpenLoopMatchesFineRk4InStateAndAllEnergies) {
  const auto p = lossy_motor();
  DcMotor<double> zoh(p, 10, Integrator::exact_zoh), rk4(p, 1000, Integrator::rk4);
  for (int k = 0; k < 1000; ++k) {
    zoh.step(voltage_profile(k), 1e-3);
    rk4.step(voltage_profile(k), 1e-3);
  }
  ASSERT_TRUE(zoh.uses_exact_zoh());
  const auto& a = zoh.state();
  const auto& b = rk4.state();
  EXPECT_NEAR(a.angle_rad, b.angle_rad, 1e-10 * std::abs(b.angle_rad));
  EXPECT_NEAR(a.velocity_rad_per_s, b.velocity_rad_per_s, 1e-10 * std::abs(b.velocity_rad_per_s));
  EXPECT_NEAR(a.current_a, b.current_a, 1e-9 * std::abs(b.current_a));
  const auto& ea = zoh.energy();
  const auto& eb = rk4.energy();
  EXPECT_NEAR(ea.electrical_j, eb.electrical_j, 1e-10 * eb.electrical_j);
  EXPECT_NEAR(ea.resistive_j, eb.resistive_j, 1e-8 * eb.resistive_j);
  EXPECT_NEAR(ea.friction_j, eb.friction_j, 1e-8 * eb.friction_j);
  EXPECT_NEAR(ea.load_j, eb.load_j, 1e-10 * std::abs(eb.load_j));
  EXPECT_GT(ea.friction_j, 0.0);
  EXPECT_GT(ea.load_j, 0.0);
}

TEST(DcMotorZoh, DefaultRk4AgreesWithZohAtPaperSettings) {
  // The default RK4 (10 substeps) against exact ZOH, as in the paper runs.
  DcMotor<double> zoh(lossy_motor(), 10, Integrator::exact_zoh), rk4(lossy_motor(), 10);
  for (int k = 0; k < 1000; ++k) {
    zoh.step(voltage_profile(k), 1e-3);
    rk4.step(voltage_profile(k), 1e-3);
  }
  EXPECT_NEAR(zoh.state().angle_rad, rk4.state().angle_rad, 1e-9 * std::abs(rk4.state().angle_rad));
  EXPECT_NEAR(zoh.state().velocity_rad_per_s, rk4.state().velocity_rad_per_s, 1e-9 * 50.0);
  EXPECT_NEAR(zoh.energy().electrical_j, rk4.energy().electrical_j, 1e-9 * rk4.energy().electrical_j);
  // RK4's quadrature of R i² over the electrical transients is the least accurate accumulator.
  EXPECT_NEAR(zoh.energy().resistive_j, rk4.energy().resistive_j, 1e-3 * rk4.energy().resistive_j);
}

TEST(DcMotorZoh, EnergyBalanceHoldsToRounding) {
  DcMotor<double> m(lossy_motor(), 10, Integrator::exact_zoh);
  for (int k = 0; k < 2000; ++k) m.step(voltage_profile(k % 1000), 1e-3);
  const auto& e = m.energy();
  const double balance = e.electrical_j - e.resistive_j - e.friction_j - e.load_j - m.stored_energy_j();
  EXPECT_LT(std::abs(balance), 1e-12 * e.electrical_j);
}

TEST(DcMotorZoh, SteadyStateAtLongPeriodWhereRk4WouldBeUnstable) {
  // Ts = 50 ms, one substep: (R/L)·Ts ≈ 362, far beyond RK4's limit; ZOH is exact.
  auto p = qube_servo_2<double>();
  p.viscous_friction_nm_s_per_rad = 1e-6;
  ASSERT_FALSE(DcMotor<double>::is_step_stable(p, 0.05, 1));
  DcMotor<double> m(p, 1, Integrator::exact_zoh);
  for (int k = 0; k < 200; ++k) m.step(2.0, 0.05);
  ASSERT_TRUE(m.uses_exact_zoh());
  // ω_ss = k_t v / (k_t k_m + R b), i_ss = b ω_ss / k_t.
  const double w_ss = p.torque_constant_nm_per_a * 2.0 /
                      (p.torque_constant_nm_per_a * p.backemf_constant_v_s_per_rad +
                       p.resistance_ohm * p.viscous_friction_nm_s_per_rad);
  EXPECT_NEAR(m.state().velocity_rad_per_s, w_ss, 1e-9 * w_ss);
  EXPECT_NEAR(m.state().current_a, p.viscous_friction_nm_s_per_rad * w_ss / p.torque_constant_nm_per_a, 1e-12);
}

TEST(DcMotorZoh, SmoothCoulombFrictionFallsBackToRk4BitForBit) {
  auto p = qube_servo_2<double>();
  p.coulomb_friction_nm = 2e-3;
  p.friction_model = FrictionModel::smooth;
  DcMotor<double> zoh(p, 10, Integrator::exact_zoh), rk4(p, 10, Integrator::rk4);
  for (int k = 0; k < 500; ++k) {
    zoh.step(voltage_profile(k), 1e-3);
    rk4.step(voltage_profile(k), 1e-3);
  }
  EXPECT_FALSE(zoh.uses_exact_zoh());
  EXPECT_EQ(zoh.state().angle_rad, rk4.state().angle_rad);
  EXPECT_EQ(zoh.state().current_a, rk4.state().current_a);
  EXPECT_EQ(zoh.energy().friction_j, rk4.energy().friction_j);
  EXPECT_FALSE(DcMotor<double>::is_linear(p));
}

// EnergyTerms::electrical skips the balance terms only: the state and the
// electrical energy are bit-identical to EnergyTerms::all, with either
// integrator and with Coulomb friction (RK4 fallback).
TEST(DcMotorZoh, ElectricalEnergyOnlyLeavesStateAndElectricalEnergyBitIdentical) {
  auto coulomb = qube_servo_2<double>(Attachment::disk);
  coulomb.coulomb_friction_nm = 2e-3;
  auto smooth = coulomb;
  smooth.friction_model = FrictionModel::smooth;
  for (const auto& p : {qube_servo_2<double>(Attachment::disk), coulomb, smooth})
    for (const Integrator integrator : {Integrator::exact_zoh, Integrator::rk4}) {
      const int substeps = std::max(10, DcMotor<double>::min_stable_substeps(p, 1e-3));
      DcMotor<double> all(p, substeps, integrator), electrical(p, substeps, integrator, EnergyTerms::electrical);
      EXPECT_EQ(electrical.energy_terms(), EnergyTerms::electrical);
      for (int k = 0; k < 500; ++k) {
        all.step(voltage_profile(k), 1e-3);
        electrical.step(voltage_profile(k), 1e-3);
      }
      EXPECT_EQ(electrical.state().angle_rad, all.state().angle_rad);
      EXPECT_EQ(electrical.state().velocity_rad_per_s, all.state().velocity_rad_per_s);
      EXPECT_EQ(electrical.state().current_a, all.state().current_a);
      EXPECT_EQ(electrical.energy().electrical_j, all.energy().electrical_j);
      EXPECT_GT(all.energy().resistive_j, 0.0);
      EXPECT_EQ(electrical.energy().resistive_j, 0.0);
      EXPECT_EQ(electrical.energy().friction_j, 0.0);
      EXPECT_EQ(electrical.energy().load_j, 0.0);
    }
}

TEST(DcMotorZoh, ScheduleChangeKeepsStateContinuousAndUsesNewParameters) {
  const auto none = qube_servo_2<double>(Attachment::none);
  auto disk = qube_servo_2<double>(Attachment::disk);
  disk.load_torque_nm = 5e-4;
  DcMotor<double> zoh(none, 10, Integrator::exact_zoh), rk4(none, 200);
  for (int k = 0; k < 1000; ++k) {
    if (k == 400) {
      const auto before = zoh.state();
      zoh.set_parameters(disk);
      rk4.set_parameters(disk);
      EXPECT_EQ(zoh.state().velocity_rad_per_s, before.velocity_rad_per_s);
      EXPECT_EQ(zoh.state().current_a, before.current_a);
      EXPECT_EQ(zoh.state().angle_rad, before.angle_rad);
      // Coefficients are recomputed in set_parameters, equal to a fresh preparation.
      DcMotor<double> fresh(disk, 10, Integrator::exact_zoh);
      fresh.prepare(1e-3);
      EXPECT_EQ(zoh.zoh_coefficients().velocity, fresh.zoh_coefficients().velocity);
      EXPECT_EQ(zoh.zoh_coefficients().load_torque_nm, disk.load_torque_nm);
    }
    zoh.step(voltage_profile(k), 1e-3);
    rk4.step(voltage_profile(k), 1e-3);
  }
  EXPECT_NEAR(zoh.state().angle_rad, rk4.state().angle_rad, 1e-9 * std::abs(rk4.state().angle_rad));
  EXPECT_NEAR(zoh.state().velocity_rad_per_s, rk4.state().velocity_rad_per_s, 1e-8);
  EXPECT_NEAR(zoh.energy().electrical_j, rk4.energy().electrical_j, 1e-9 * rk4.energy().electrical_j);
  EXPECT_NEAR(zoh.energy().load_j, rk4.energy().load_j, 1e-9 * std::abs(rk4.energy().load_j));
}

TEST(DcMotorZoh, FloatMatchesDouble) {
  DcMotor<float> f(qube_servo_2<float>(), 10, Integrator::exact_zoh);
  DcMotor<double> d(qube_servo_2<double>(), 10, Integrator::exact_zoh);
  for (int k = 0; k < 1000; ++k) {
    f.step(float(voltage_profile(k)), 1e-3f);
    d.step(voltage_profile(k), double(1e-3f));
  }
  EXPECT_TRUE(f.uses_exact_zoh());
  EXPECT_NEAR(f.state().angle_rad, d.state().angle_rad, 1e-5 * std::abs(d.state().angle_rad));
  EXPECT_NEAR(f.energy().electrical_j, d.energy().electrical_j, 1e-5 * d.energy().electrical_j);
}

// Closed loop: docs/model.md §4 with the ideal sensor.
struct LoopResult {
  double rms_deg = 0, energy_electrical_j = 0, final_angle = 0;
};
template <typename Controller>
LoopResult closed_loop(Controller controller, Integrator integrator, Attachment attachment, bool sine) {
  DcMotor<double> motor(qube_servo_2<double>(attachment), 10, integrator);
  const auto reference = sine ? paper_sine<double>() : paper_ramp<double>();
  IdealSensor<double> sensor;
  double previous_v = 0.0, sum_sq = 0.0;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    const auto m = sensor.sample(motor.state(), 1e-3);
    const auto ref = reference.evaluate(k * 1e-3);
    const double v = limit_voltage(controller.update({m, ref, previous_v, 1e-3}), 5.0).voltage_v;
    const double e = ref.angle_rad - motor.state().angle_rad;
    sum_sq += e * e;
    motor.step(v, 1e-3);
    previous_v = v;
  }
  return {std::sqrt(sum_sq / n) * 57.29577951308232, motor.energy().electrical_j, motor.state().angle_rad};
}

TEST(DcMotorZoh, ClosedLoopFiguresAgreeWithRk4) {
  for (const bool sine : {false, true})
    for (const auto att : {Attachment::none, Attachment::disk}) {
      SCOPED_TRACE(testing::Message() << "sine " << sine << " disk " << (att == Attachment::disk));
      // Smooth law: the trajectories coincide to integration accuracy.
      const auto pz = closed_loop(PidController<double>(), Integrator::exact_zoh, att, sine);
      const auto pr = closed_loop(PidController<double>(), Integrator::rk4, att, sine);
      EXPECT_NEAR(pz.rms_deg, pr.rms_deg, 1e-6 * pr.rms_deg);
      EXPECT_NEAR(pz.energy_electrical_j, pr.energy_electrical_j, 1e-6 * pr.energy_electrical_j);
      // Switching law (sign(σ)): ~1e-13 differences may flip a switching
      // decision near σ = 0, so the figures agree to a looser, stated tolerance.
      for (const auto mode : {SwitchingGainMode::fixed, SwitchingGainMode::adaptive}) {
        SlidingModeParameters<double> p;
        p.mode = mode;
        const auto sz = closed_loop(SlidingModeController<double>(p), Integrator::exact_zoh, att, sine);
        const auto sr = closed_loop(SlidingModeController<double>(p), Integrator::rk4, att, sine);
        EXPECT_NEAR(sz.rms_deg, sr.rms_deg, 5e-3 * sr.rms_deg);
        EXPECT_NEAR(sz.energy_electrical_j, sr.energy_electrical_j, 1e-3 * sr.energy_electrical_j);
        EXPECT_NEAR(sz.final_angle, sr.final_angle, 1e-3);
      }
    }
}

TEST(DcMotorZoh, AlternatingTwoPeriodsKeepsBothCoefficientSetsExactly) {
  const MotorParameters<double> linear = qube_servo_2<double>(Attachment::disk);
  MotorParameters<double> friction = linear;
  friction.coulomb_friction_nm = 1.5e-3;
  friction.static_friction_nm = 2.5e-3;
  Compliance<double> shaft;
  shaft.motor_side_inertia_kgm2 = 0.3 * linear.inertia_kgm2;
  shaft.stiffness_nm_per_rad = 2.0;
  shaft.damping_nm_s_per_rad = 1e-4;
  Compliance<double> play;
  play.motor_side_inertia_kgm2 = 0.3 * linear.inertia_kgm2;
  play.backlash_rad = 0.02;
  struct Case {
    const char* name;
    MotorParameters<double> p;
    Compliance<double> c;
    double current_limit_a;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const Case& c : {Case{"linear", linear, {}, inf}, Case{"stick-slip", friction, {}, inf},
                        Case{"current limit", linear, {}, 0.2}, Case{"compliant", linear, shaft, inf},
                        Case{"backlash", linear, play, inf}}) {
    DcMotor<double> kept(c.p, 10, Integrator::exact_zoh), anew(kept);
    kept.set_compliance(c.c);
    anew.set_compliance(c.c);
    kept.set_current_limit(c.current_limit_a);
    anew.set_current_limit(c.current_limit_a);
    const double ts = 2e-3, delay = 1.3e-3;
    for (int k = 0; k < 600; ++k) {
      const double v = 3.0 * std::sin(0.02 * k) + (k % 50 < 25 ? 0.5 : -0.5);
      if (k == 300) {  // a change of parameters mid-run drops what was kept
        MotorParameters<double> heavier = c.p;
        heavier.inertia_kgm2 *= 1.5;
        kept.set_parameters(heavier);
        anew.set_parameters(heavier);
      }
      for (const double piece : {delay, ts - delay}) {
        kept.step(v, piece);
        anew.prepare(piece);  // computed again for every piece
        anew.step(v, piece);
        ASSERT_EQ(kept.state().angle_rad, anew.state().angle_rad) << c.name << " " << k;
        ASSERT_EQ(kept.state().current_a, anew.state().current_a) << c.name << " " << k;
        ASSERT_EQ(kept.energy().electrical_j, anew.energy().electrical_j) << c.name << " " << k;
        ASSERT_EQ(kept.twist_rad(), anew.twist_rad()) << c.name << " " << k;
      }
    }
    EXPECT_NE(kept.state().angle_rad, 0.0) << c.name;
  }
}

}  // namespace
}  // namespace dcservo
