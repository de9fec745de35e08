// Tests of the compliant (two-mass) drive (drivetrain.hpp, dc_motor.hpp,
// docs/model.md §1, "Compliant drive"): with the motor decoupled (k_t, k_m, b
// and c near 0) a twist oscillates at ω_n = √(k(1/J_m' + 1/J_l)) to 0.5 %
// (the contract; measured far closer), and the total angular momentum
// J_m' ω_m + J_l ω_l, which only the shaft's internal torque acts on, stays
// constant with damping while the stored energy only falls; the energy
// balance closes with the shaft damping and both sides' friction; as k → ∞ the
// load follows the rigid reflected plant with an error that falls like 1/k;
// a scenario with a finite stiffness runs through the loader, and what the
// two-mass model cannot combine yet is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "dcservo/dc_motor.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/lab/plant_summary.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;

MotorParameters<double> decoupled() {
  MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  p.torque_constant_nm_per_a = 1e-12;
  p.backemf_constant_v_s_per_rad = 1e-12;
  p.viscous_friction_nm_s_per_rad = 0.0;
  return p;
}

TEST(TwoMass, ATwistOscillatesAtTheClosedFormResonance) {
  const auto p = decoupled();
  Compliance<double> c;
  c.motor_side_inertia_kgm2 = 0.4 * p.inertia_kgm2;
  c.stiffness_nm_per_rad = 50.0;
  const double jm = c.motor_side_inertia_kgm2, jl = p.inertia_kgm2 - jm;
  const double wn = std::sqrt(c.stiffness_nm_per_rad * (1.0 / jm + 1.0 / jl));
  const double period = 2.0 * std::numbers::pi / wn, ts = period / 200.0;
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({});
  motor.set_two_mass_state(0.0, 0.01);
  std::vector<double> crossings;
  double previous = motor.twist_rad();
  for (int k = 0; k < 200 * 20; ++k) {
    motor.step(0.0, ts);
    const double now = motor.twist_rad();
    if ((previous > 0.0) != (now > 0.0)) crossings.push_back((k + previous / (previous - now)) * ts);
    previous = now;
    ASSERT_NEAR(jm * motor.motor_velocity_rad_per_s() + jl * motor.state().velocity_rad_per_s, 0.0,
                1e-12 * jm * 0.01 * wn);
  }
  ASSERT_GE(crossings.size(), 38u);
  const double measured = 2.0 * (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  EXPECT_NEAR(measured, period, 0.005 * period);
  EXPECT_NEAR(measured, period, 1e-4 * period);  // what it is: linear interpolation of a sampled sine
  EXPECT_NEAR(motor.stored_energy_j(), 0.5 * c.stiffness_nm_per_rad * 0.01 * 0.01, 1e-9 * 0.5 * 50.0 * 1e-4);
}

TEST(TwoMass, DampingKeepsTheMomentumAndOnlyLowersTheStoredEnergy) {
  const auto p = decoupled();
  Compliance<double> c;
  c.motor_side_inertia_kgm2 = 0.3 * p.inertia_kgm2;
  c.stiffness_nm_per_rad = 20.0;
  c.damping_nm_s_per_rad = 2e-4;
  const double jm = c.motor_side_inertia_kgm2, jl = p.inertia_kgm2 - jm;
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({0.0, 5.0, 0.0});  // both sides at 5 rad/s ...
  motor.set_two_mass_state(-3.0, 0.02);  // ... but the rotor side at −3 with a twist
  const double momentum = jm * -3.0 + jl * 5.0;
  double energy = motor.stored_energy_j();
  for (int k = 0; k < 20000; ++k) {  // 2 s: the twist decays at c/(2μ) ≈ 23 1/s
    motor.step(0.0, 1e-4);
    ASSERT_NEAR(jm * motor.motor_velocity_rad_per_s() + jl * motor.state().velocity_rad_per_s, momentum,
                5e-9 * std::abs(jl * 5.0));  // the exponential's rounding: measured 1.35e-9 after 20 000 steps
    ASSERT_LE(motor.stored_energy_j(), energy * (1.0 + 1e-12));
    energy = motor.stored_energy_j();
  }
  // In the end both sides turn together at the common speed momentum/J_eq, with no twist.
  EXPECT_NEAR(motor.state().velocity_rad_per_s, momentum / p.inertia_kgm2, 1e-6);
  EXPECT_NEAR(motor.motor_velocity_rad_per_s(), momentum / p.inertia_kgm2, 1e-6);
  EXPECT_NEAR(motor.twist_rad(), 0.0, 1e-9);
}

TEST(TwoMass, TheEnergyBalanceClosesWithTheShaftDampingAndBothSidesFriction) {
  // electrical = resistive + (b_m' ω_m² + b_l ω_l² + c (ω_m − ω_l)²) + load + Δ(½J_m'ω_m² + ½J_lω_l² + ½kδ² + ½Li²).
  MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  p.viscous_friction_nm_s_per_rad = 4e-5;
  p.load_torque_nm = 2e-3;
  Compliance<double> c;
  c.motor_side_inertia_kgm2 = 0.3 * p.inertia_kgm2;
  c.motor_side_viscous_nm_s_per_rad = 1.5e-5;
  c.stiffness_nm_per_rad = 20.0;
  c.damping_nm_s_per_rad = 2e-4;
  DcMotor<double> motor(p, 1, Integrator::exact_zoh);
  motor.set_compliance(c);
  motor.reset({});
  for (int k = 0; k < 2000; ++k) motor.step(k % 200 < 100 ? 4.0 : -3.0, 1e-3);
  const MotorEnergy<double>& e = motor.energy();
  const double scale = std::abs(e.electrical_j) + e.resistive_j + e.friction_j + std::abs(e.load_j);
  EXPECT_GT(e.friction_j, 1e-3 * scale);
  EXPECT_NEAR(e.electrical_j, e.resistive_j + e.friction_j + e.load_j + motor.stored_energy_j(), 1e-9 * scale);
  // Without the shaft damping the balance closes too (the damping's term is its own).
  Compliance<double> undamped = c;
  undamped.damping_nm_s_per_rad = 0.0;
  DcMotor<double> other(p, 1, Integrator::exact_zoh);
  other.set_compliance(undamped);
  other.reset({});
  for (int k = 0; k < 2000; ++k) other.step(k % 200 < 100 ? 4.0 : -3.0, 1e-3);
  EXPECT_NEAR(other.energy().electrical_j,
              other.energy().resistive_j + other.energy().friction_j + other.energy().load_j + other.stored_energy_j(),
              1e-9 * scale);
}

TEST(TwoMass, AStiffDriveTendsToTheRigidOneAsOneOverTheStiffness) {
  const MotorParameters<double> p = qube_servo_2<double>(Attachment::disk);
  DcMotor<double> rigid(p, 1, Integrator::exact_zoh);
  for (int k = 0; k < 500; ++k) rigid.step(k < 250 ? 2.0 : -1.0, 1e-3);
  auto error_at = [&](double stiffness) {
    Compliance<double> c;
    c.motor_side_inertia_kgm2 = 0.5 * p.inertia_kgm2;
    c.stiffness_nm_per_rad = stiffness;
    const double mu = 0.25 * p.inertia_kgm2;                       // J_m' J_l / (J_m' + J_l)
    c.damping_nm_s_per_rad = 2.0 * 0.5 * std::sqrt(stiffness * mu);  // ζ = 0.5
    DcMotor<double> motor(p, 1, Integrator::exact_zoh);
    motor.set_compliance(c);
    for (int k = 0; k < 500; ++k) motor.step(k < 250 ? 2.0 : -1.0, 1e-3);
    return std::abs(motor.state().angle_rad - rigid.state().angle_rad);
  };
  const double theta = std::abs(rigid.state().angle_rad);
  double previous = 1e300;
  for (double stiffness : {1e1, 1e2, 1e3}) {  // measured: 9.8e-5, 9.8e-6, 1.0e-6 rad of 7.8 rad
    const double error = error_at(stiffness);
    EXPECT_LT(error, previous / 5.0) << "k " << stiffness;
    previous = error;
  }
  // Stiffer still, ω_n·Ts grows to 10²–10³ and the exponential's rounding takes over (measured
  // 3.7e-7, 8.6e-6, 5.2e-5 rad for k = 1e4, 1e5, 1e6; docs/model.md §1, Compliant drive).
  for (double stiffness : {1e4, 1e5, 1e6}) EXPECT_LT(error_at(stiffness), 1e-5 * theta) << "k " << stiffness;
}

const char* kLoop =
    "duration_s = 2.0\n"
    "[reference]\ntype = \"sine\"\namplitude_rad = 1.0\nfrequency_hz = 1.0\n"
    "[[controller]]\ntype = \"pid\"\n";

TEST(TwoMass, AScenarioWithAFiniteStiffnessRunsAndTheUnsupportedMixesAreRefused) {
  const std::string gear = "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n";
  const io::Scenario sc = io::load_scenario_string(
      std::string(kLoop) + gear + "gear_stiffness_nm_per_rad = 40.0\ngear_damping_nm_s_per_rad = 0.01\n", "compliant");
  EXPECT_TRUE(sc.loop_settings().compliance.active());
  // `dcservo plant`: the resonance of the SRV02's rotor side, η_g N² (J_rotor + J_tach), against the rest of J_eq.
  const double jm = 0.90 * 70.0 * 70.0 * (3.90e-7 + 7.06e-8), jl = sc.motor.inertia_kgm2 - jm;
  ASSERT_GT(jl, 0.0);
  const auto summary = io::plant_summary(sc);
  ASSERT_TRUE(summary.resonance_hz.has_value());
  EXPECT_NEAR(*summary.resonance_hz, std::sqrt(40.0 * (1.0 / jm + 1.0 / jl)) / (2.0 * std::numbers::pi),
              1e-9 * *summary.resonance_hz);
  const io::ControllerResult r = io::run_controller<double>(sc, 0, true);
  const io::Scenario stiff_sc = io::load_scenario_string(std::string(kLoop) + gear, "rigid");
  const io::ControllerResult rigid = io::run_controller<double>(stiff_sc, 0, true);
  EXPECT_TRUE(std::isfinite(r.figures.rms_error_deg));
  EXPECT_NE(r.figures.rms_error_deg, rigid.figures.rms_error_deg);
  EXPECT_NEAR(r.figures.rms_error_deg, rigid.figures.rms_error_deg, 0.2 * rigid.figures.rms_error_deg);
  for (const std::string extra : {"coulomb_friction_nm = 1e-4\n", "backlash_rad = 0.01\n"}) {
    try {
      (void)io::load_scenario_string(std::string(kLoop) + gear + "gear_stiffness_nm_per_rad = 40.0\n" + extra, "mix");
      ADD_FAILURE() << extra << " was accepted";
    } catch (const io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("not yet supported"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)io::load_scenario_string(std::string(kLoop) + gear + "gear_stiffness_nm_per_rad = 40.0\n"
                                              "[driver]\ncurrent_limit_a = 1.0\n", "limit"),
               io::ConfigError);
  EXPECT_THROW((void)io::load_scenario_string(std::string("integrator = \"rk4\"\n") + kLoop + gear +
                                                  "gear_stiffness_nm_per_rad = 40.0\n", "rk4"),
               io::ConfigError);
}

}  // namespace
