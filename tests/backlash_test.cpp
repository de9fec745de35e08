// Tests of backlash (play in a rigid drive; drivetrain.hpp, dc_motor.hpp,
// docs/model.md §1, "Backlash") against closed forms and invariants: the load
// does not move while the rotor side crosses the play, and the side is reached
// at the instant the rotor alone reaches it (to 1e-9·Ts); an impact keeps the
// angular momentum and loses exactly ½ μ Δω² of kinetic energy (booked in
// impact_loss_j); a play shrinking to zero gives the rigid drive, the load
// lagging by less than the play; the energy balance closes with the
// impact loss; an encoder on the motor shaft reads the rotor side inside the
// play, in the bare plant and in a closed loop; and the scenario path accepts
// backlash and refuses what it cannot combine with it yet.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dcservo/dc_motor.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;

Compliance<double> play(const MotorParameters<double>& p, double backlash_rad, double rotor_share = 0.3) {
  Compliance<double> c;
  c.motor_side_inertia_kgm2 = rotor_share * p.inertia_kgm2;
  c.backlash_rad = backlash_rad;
  return c;
}

TEST(Backlash, TheLoadStandsStillWhileTheRotorCrossesThePlayAndMeetsItWhenTheRotorAloneWould) {
  const MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  const Compliance<double> c = play(p, 0.2);
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({});
  const double ts = 1e-3;
  double impact_at = -1.0;
  for (int k = 0; k < 1000 && impact_at < 0.0; ++k) {
    motor.step(2.0, ts);
    if (motor.impacts() > 0) {
      impact_at = k * ts + motor.last_events().time_s[0];
      break;
    }
    ASSERT_EQ(motor.state().angle_rad, 0.0) << k;
    ASSERT_EQ(motor.state().velocity_rad_per_s, 0.0) << k;
  }
  ASSERT_GT(impact_at, 0.0);
  // The rotor alone (its inertia J_m', all the viscous friction on the load side, here b_m' = 0)
  // from rest at 2 V: its angle at impact_at is half the play.
  MotorParameters<double> rotor = p;
  rotor.inertia_kgm2 = c.motor_side_inertia_kgm2;
  rotor.viscous_friction_nm_s_per_rad = 0.0;
  DcMotor<double> alone(rotor, 1, Integrator::exact_zoh);
  alone.step(2.0, impact_at);
  EXPECT_NEAR(alone.state().angle_rad, 0.1, 1e-9 * 0.1);
}

TEST(Backlash, AnImpactKeepsTheMomentumAndLosesHalfTheReducedInertiaTimesTheSpeedDifferenceSquared) {
  const MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  const Compliance<double> c = play(p, 0.05);
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({});
  const double jm = c.motor_side_inertia_kgm2, jl = p.inertia_kgm2 - jm, mu = jm * jl / p.inertia_kgm2;
  double booked = 0.0;  // the losses of the samples with exactly one impact
  std::uint64_t seen = 0, checked = 0;
  for (int k = 0; k < 3000; ++k) {
    motor.step(k % 400 < 200 ? 3.0 : -3.0, 1e-3);  // reversals cross the play again and again
    if (motor.impacts() == seen + 1) {
      const BacklashImpact& i = motor.last_impact();
      EXPECT_NEAR(p.inertia_kgm2 * i.velocity_after_rad_per_s,
                  jm * i.motor_velocity_before_rad_per_s + jl * i.load_velocity_before_rad_per_s,
                  1e-12 * jm * std::abs(i.motor_velocity_before_rad_per_s));
      const double dw = i.motor_velocity_before_rad_per_s - i.load_velocity_before_rad_per_s;
      EXPECT_NEAR(i.loss_j, 0.5 * mu * dw * dw, 1e-9 * 0.5 * mu * dw * dw + 1e-18);
      booked += i.loss_j;
      ++checked;
    }
    seen = motor.impacts();
  }
  EXPECT_GT(checked, 10u);
  EXPECT_GE(motor.impact_loss_j(), booked * (1.0 - 1e-12));
  EXPECT_GT(booked, 0.0);
}

TEST(Backlash, TheEnergyBalanceClosesAcrossImpactsAndReleasesWithDampingOnBothSides) {
  // k_t = k_m (the QUBE), viscous friction on both sides, a load torque, an inductance:
  // electrical = resistive + friction + load + impact loss + Δ stored, to 1e-9 of the flows.
  MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  p.viscous_friction_nm_s_per_rad = 4e-5;
  p.load_torque_nm = 2e-3;
  Compliance<double> c = play(p, 0.05);
  c.motor_side_viscous_nm_s_per_rad = 1.5e-5;
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({});
  const double stored0 = motor.stored_energy_j();
  for (int k = 0; k < 3000; ++k) motor.step(k % 300 < 150 ? 4.0 : -3.0, 1e-3);
  ASSERT_GT(motor.impacts(), 10u);
  const MotorEnergy<double>& e = motor.energy();
  const double out = e.resistive_j + e.friction_j + e.load_j + motor.impact_loss_j() +
                     (motor.stored_energy_j() - stored0);
  const double scale = std::abs(e.electrical_j) + e.resistive_j + e.friction_j + std::abs(e.load_j);
  EXPECT_GT(e.friction_j, 0.0);
  EXPECT_GT(motor.impact_loss_j(), 1e-6 * scale);
  EXPECT_NEAR(e.electrical_j, out, 1e-9 * scale);
  // Without the booked impact loss it does not close: the loss is real, not rounding.
  EXPECT_GT(std::abs(e.electrical_j - (out - motor.impact_loss_j())), 1e3 * 1e-9 * scale);
}

TEST(Backlash, AnEncoderOnTheMotorShaftReadsTheRotorSideNotTheLoad) {
  const MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(play(p, 0.2));
  motor.reset({});
  for (int k = 0; k < 5; ++k) motor.step(2.0, 1e-3);  // inside the play: the load has not moved
  ASSERT_EQ(motor.impacts(), 0u);
  EXPECT_EQ(motor.state().angle_rad, 0.0);
  EXPECT_GT(motor.motor_side_state().angle_rad, 0.0);
  EXPECT_EQ(motor.motor_side_state().angle_rad, motor.twist_rad());
  EXPECT_EQ(motor.motor_side_state().velocity_rad_per_s, motor.motor_velocity_rad_per_s());
  EXPECT_EQ(motor.sensed_state(false).angle_rad, 0.0);
}

TEST(Backlash, ThePlayShrinkingToZeroGivesTheRigidDrive) {
  const MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  DcMotor<double> rigid(p, 1, Integrator::exact_zoh);
  for (int k = 0; k < 800; ++k) rigid.step(k % 400 < 200 ? 2.0 : -2.0, 1e-3);
  double previous = 1e300;
  for (double backlash : {1e-2, 1e-3, 1e-4}) {
    DcMotor<double> motor(p, 1, Integrator::exact_zoh);
    motor.set_compliance(play(p, backlash));
    for (int k = 0; k < 800; ++k) motor.step(k % 400 < 200 ? 2.0 : -2.0, 1e-3);
    const double error = std::abs(motor.state().angle_rad - rigid.state().angle_rad);
    EXPECT_LT(error, backlash) << backlash;  // the load lags by at most the play
    EXPECT_LT(error, previous) << backlash;
    previous = error;
  }
}

const char* kLoop =
    "duration_s = 2.0\n"
    "[reference]\ntype = \"sine\"\namplitude_rad = 1.0\nfrequency_hz = 1.0\n"
    "[[controller]]\ntype = \"pid\"\n";

TEST(Backlash, InAClosedLoopAMotorSideEncoderSeesThePlayAndAnOutputEncoderDoesNot) {
  const std::string gear = "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\nbacklash_rad = 0.05\n";
  for (const std::string mount : {"motor", "output"}) {
    const io::Scenario sc = io::load_scenario_string(
        std::string(kLoop) + gear + "[sensor]\nmodel = \"encoder\"\ncounts_per_rev = 1000000\nmount = \"" + mount + "\"\n",
        "mount");
    const bool on_motor = mount == "motor";
    EXPECT_EQ(sc.loop_settings().sensor_on_motor_side, on_motor);
    const io::ControllerResult r = io::run_controller<double>(sc, 0, true);
    const auto& theta = r.trace.column("theta_rad");
    const auto& seen = r.trace.column("theta_meas_rad");
    double gap = 0.0;
    for (std::size_t k = 0; k < theta.size(); ++k) gap = std::max(gap, std::abs(seen[k] - theta[k]));
    const double count = 2.0 * M_PI / sc.counts_per_output_rev();
    if (on_motor) {
      EXPECT_GT(gap, 0.5 * 0.025) << "the rotor side never crossed the play";
      EXPECT_LE(gap, 0.025 + count);
    } else {
      EXPECT_LE(gap, count);
    }
  }
  // excite's log is the encoder's too: on the motor shaft it records the rotor side, not θ_l.
  auto log_of = [&](const std::string& mount) {
    return io::excite(io::load_scenario_string(std::string(kLoop) + gear + "[sensor]\nmodel = \"encoder\"\n"
                                               "counts_per_rev = 1000000\nmount = \"" + mount + "\"\n", "excite"),
                      io::ExcitationOptions{}).angle_rad;
  };
  const std::vector<double> rotor = log_of("motor"), load = log_of("output");
  ASSERT_EQ(rotor.size(), load.size());
  double apart = 0.0;
  for (std::size_t k = 0; k < rotor.size(); ++k) apart = std::max(apart, std::abs(rotor[k] - load[k]));
  EXPECT_GT(apart, 0.5 * 0.025);
  EXPECT_LE(apart, 0.025 + 2.0 * 2.0 * M_PI / 1e6);
}

TEST(Backlash, AScenarioWithPlayRunsAndTheUnsupportedMixesAreRefused) {
  const std::string gear = "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n";
  const io::Scenario sc = io::load_scenario_string(std::string(kLoop) + gear + "backlash_rad = 0.02\n", "play");
  EXPECT_TRUE(sc.loop_settings().compliance.has_play());
  const io::ControllerResult r = io::run_controller<double>(sc, 0, true);
  EXPECT_TRUE(std::isfinite(r.figures.rms_error_deg));
  ASSERT_TRUE(r.backlash.has_value());  // the sine reverses: the play is crossed and its sides meet
  EXPECT_GT(r.backlash->impacts, 0u);
  EXPECT_GT(r.backlash->impact_loss_j, 0.0);
  EXPECT_FALSE(io::run_controller<double>(io::load_scenario_string(std::string(kLoop) + gear, "rigid"), 0, false).backlash);
  for (const std::string extra : {"coulomb_friction_nm = 1e-4\n", "gear_stiffness_nm_per_rad = 40.0\n"}) {
    try {
      (void)io::load_scenario_string(std::string(kLoop) + gear + "backlash_rad = 0.02\n" + extra, "mix");
      ADD_FAILURE() << extra << " was accepted";
    } catch (const io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("not yet supported"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
