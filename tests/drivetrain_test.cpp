// Tests of drivetrain.hpp and the scenario path that uses it (docs/model.md §1,
// Gearbox): the defaults return the direct-drive plant bit for bit; a rigid
// geared scenario runs exactly as its hand-reflected single-mass equivalent;
// the SRV02 presets give the manual's first-order model; a motor-side encoder
// has N times the counts; the datasheet derivation inverts the steady-state
// motor (backlash and the compliant drive: backlash_test.cpp, two_mass_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "dcservo/datasheet_motor.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/lab/plant_summary.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;
using namespace dcservo::io;

std::string number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

const char* kLoop =
    "duration_s = 2.0\n"
    "[reference]\ntype = \"sine\"\namplitude_rad = 1.0\nfrequency_hz = 1.0\n"
    "[[controller]]\ntype = \"smc-adaptive\"\n"
    "[[controller]]\ntype = \"pid\"\n"
    "[[controller]]\ntype = \"lqr\"\n";

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(Drivetrain, DefaultsReturnTheDirectDrivePlantBitForBit) {
  MotorParameters<double> m = qube_servo_2<double>(Attachment::disk);
  m.viscous_friction_nm_s_per_rad = 1.234e-5;
  m.coulomb_friction_nm = 3.21e-4;
  const MotorParameters<double> r = reflect_to_output(m, Drivetrain<double>{});
  EXPECT_EQ(r.torque_constant_nm_per_a, m.torque_constant_nm_per_a);
  EXPECT_EQ(r.backemf_constant_v_s_per_rad, m.backemf_constant_v_s_per_rad);
  EXPECT_EQ(r.inertia_kgm2, m.inertia_kgm2);
  EXPECT_EQ(r.viscous_friction_nm_s_per_rad, m.viscous_friction_nm_s_per_rad);
  EXPECT_EQ(r.coulomb_friction_nm, m.coulomb_friction_nm);
  EXPECT_TRUE(Drivetrain<double>{}.direct());
}

TEST(Drivetrain, ReflectionIsTheRigidGearsEquations) {
  MotorParameters<double> m;
  m.inertia_kgm2 = 2e-6;
  m.viscous_friction_nm_s_per_rad = 1e-6;
  m.coulomb_friction_nm = 1e-4;
  Drivetrain<double> g;
  g.gear_ratio = 30;
  g.gear_efficiency = 0.8;
  g.motor_efficiency = 0.7;
  g.output_inertia_kgm2 = 1e-3;
  g.output_viscous_friction_nm_s_per_rad = 2e-3;
  g.output_coulomb_friction_nm = 5e-3;
  const MotorParameters<double> r = reflect_to_output(m, g);
  // Power balance of the ideal gear with losses: output torque η_g N τ_m, output speed ω_m/N.
  EXPECT_NEAR(r.inertia_kgm2, 0.8 * 900 * 2e-6 + 1e-3, 1e-15);
  EXPECT_NEAR(r.viscous_friction_nm_s_per_rad, 0.8 * 900 * 1e-6 + 2e-3, 1e-15);
  EXPECT_NEAR(r.coulomb_friction_nm, 0.8 * 30 * 1e-4 + 5e-3, 1e-15);
  EXPECT_NEAR(r.torque_constant_nm_per_a, 0.8 * 0.7 * 30 * m.torque_constant_nm_per_a, 1e-15);
  EXPECT_NEAR(r.backemf_constant_v_s_per_rad, 30 * m.backemf_constant_v_s_per_rad, 1e-15);
  EXPECT_EQ(r.resistance_ohm, m.resistance_ohm);
  EXPECT_EQ(r.inductance_h, m.inductance_h);
}

TEST(Drivetrain, RigidGearedScenarioRunsAsItsHandReflectedEquivalent) {
  // A geared motor, written with the gear keys ...
  const double n = 25.0, eg = 0.85, em = 0.75, jm = 3e-6, bm = 2e-7, jl = 4e-4, bl = 1e-4;
  const double r_ohm = 4.0, l_h = 1e-3, kt = 0.02, km = 0.021;
  const std::string geared = std::string("name = \"geared\"\n") + kLoop +
                             "[plant]\nresistance_ohm = " + number(r_ohm) + "\ninductance_h = " + number(l_h) +
                             "\ntorque_constant_nm_per_a = " + number(kt) + "\nbackemf_constant_v_s_per_rad = " +
                             number(km) + "\nrotor_inertia_kgm2 = " + number(jm) +
                             "\nhub_mass_kg = 0.0\nviscous_friction_nm_s_per_rad = " + number(bm) +
                             "\ngear_ratio = " + number(n) + "\ngear_efficiency = " + number(eg) +
                             "\nmotor_efficiency = " + number(em) + "\noutput_inertia_kgm2 = " + number(jl) +
                             "\noutput_viscous_friction_nm_s_per_rad = " + number(bl) + "\n";
  // ... and the same motor folded by hand into direct-drive constants (docs/model.md §1).
  const double jeq = eg * n * n * jm + jl, beq = eg * n * n * bm + bl;
  const std::string direct = std::string("name = \"direct\"\n") + kLoop + "[plant]\nresistance_ohm = " +
                             number(r_ohm) + "\ninductance_h = " + number(l_h) + "\ntorque_constant_nm_per_a = " +
                             number(eg * em * n * kt) + "\nbackemf_constant_v_s_per_rad = " + number(n * km) +
                             "\nrotor_inertia_kgm2 = " + number(jeq) + "\nhub_mass_kg = 0.0\nviscous_friction_nm_s_per_rad = " +
                             number(beq) + "\n";
  const ScenarioResult a = run_scenario(load_scenario_string(geared, "geared"), false);
  const ScenarioResult b = run_scenario(load_scenario_string(direct, "direct"), false);
  ASSERT_EQ(a.controllers.size(), 3u);
  for (std::size_t c = 0; c < a.controllers.size(); ++c) {
    const Figures& fa = a.controllers[c].figures;
    const Figures& fb = b.controllers[c].figures;
    EXPECT_LT(rel(fa.rms_error_deg, fb.rms_error_deg), 1e-9) << c;
    EXPECT_LT(rel(fa.max_abs_error_deg, fb.max_abs_error_deg), 1e-9) << c;
    EXPECT_LT(rel(fa.energy_paper_j, fb.energy_paper_j), 1e-9) << c;
    EXPECT_LT(rel(fa.energy_electrical_j, fb.energy_electrical_j), 1e-9) << c;
    EXPECT_LT(rel(fa.mean_abs_voltage_v, fb.mean_abs_voltage_v), 1e-9) << c;
    EXPECT_GT(fa.rms_error_deg, 0.0);
  }
}

TEST(Drivetrain, Srv02HighGearWithTheDiscIsTheManualsFirstOrderModel) {
  const Scenario sc = load_scenario_string(
      std::string(kLoop) + "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n", "srv02");
  const PlantSummary p = plant_summary(sc);
  // SRV02 User Manual: K ≈ 1.53 rad/(V·s), τ ≈ 0.0254 s with the disc load.
  EXPECT_LT(rel(p.k_rad_per_v_s, 1.53), 0.02) << p.k_rad_per_v_s;
  EXPECT_LT(rel(p.tau_s, 0.0254), 0.02) << p.tau_s;
  // Without external load the reflected inertia is the manual's J_eq.
  EXPECT_NEAR(sc.nominal.inertia_kgm2, 2.08e-3, 1e-12);
  EXPECT_DOUBLE_EQ(p.gear_ratio, 70.0);
  EXPECT_FALSE(p.resonance_hz.has_value());
}

TEST(Drivetrain, Srv02LowGearFollowsTheManualsModelEquations) {
  const Scenario sc = load_scenario_string(std::string(kLoop) + "[plant]\npreset = \"srv02-low-gear\"\n", "srv02");
  const PlantSummary p = plant_summary(sc);
  // The manual's model: K = η_g η_m k_t N/(R B_eq + η_g η_m k_t k_m N²), τ = R J_eq/(R B_eq + η_g η_m k_t k_m N²).
  const double n = 14, e = 0.9 * 0.69, k = 7.68e-3, r = 2.6, jeq = 9.76e-5, beq = 1.5e-4;
  const double den = r * beq + e * k * k * n * n;
  EXPECT_LT(rel(p.k_rad_per_v_s, e * k * n / den), 1e-9);
  EXPECT_LT(rel(p.tau_s, r * jeq / den), 1e-9);
}

TEST(Drivetrain, MotorSideEncoderHasGearRatioTimesTheCounts) {
  for (const char* mount : {"output", "motor"}) {
    const Scenario sc = load_scenario_string(std::string(kLoop) +
                                                 "[plant]\npreset = \"srv02-high-gear\"\n[sensor]\nmodel = \"encoder\"\n"
                                                 "counts_per_rev = 512\nmount = \"" + mount + "\"\n",
                                             "mount");
    const int counts = std::string(mount) == "motor" ? 512 * 70 : 512;
    EXPECT_EQ(sc.counts_per_output_rev(), counts);
    const ControllerResult r = run_controller<double>(sc, 1, true);
    const auto& theta = r.trace.column("theta_meas_rad");
    std::size_t distinct = 0;
    for (double x : theta) {
      const double c = x * counts / (2.0 * std::numbers::pi);
      EXPECT_NEAR(c, std::round(c), 1e-6);
      if (std::abs(c - std::round(c)) > 1e-6) break;
      distinct += std::abs(x) > 0.0;
    }
    EXPECT_GT(distinct, 100u);
  }
}

TEST(DatasheetMotor, DerivationInvertsTheSteadyStateMotor) {
  // A motor with known constants; its sheet is what its steady states give at 12 V.
  const double r = 3.0, k = 0.02, km = 0.021, tc = 1.5e-3, v = 12.0;
  DatasheetMotor<double> s;
  s.rated_voltage_v = v;
  s.stall_current_a = v / r;
  s.stall_torque_nm = k * v / r;
  s.no_load_current_a = tc / k;
  s.no_load_speed_rpm = (v - r * tc / k) / km * 60.0 / (2.0 * std::numbers::pi);
  s.rotor_inertia_kgm2 = 5e-6;
  const MotorParameters<double> m = motor_from_datasheet(s, MotorParameters<double>{});
  EXPECT_LT(rel(m.resistance_ohm, r), 1e-12);
  EXPECT_LT(rel(m.torque_constant_nm_per_a, k), 1e-12);
  EXPECT_LT(rel(m.backemf_constant_v_s_per_rad, km), 1e-12);
  EXPECT_LT(rel(m.coulomb_friction_nm, tc), 1e-12);
  EXPECT_EQ(m.inertia_kgm2, 5e-6);
  EXPECT_TRUE(datasheet_problem(s).empty());
  s.no_load_current_a = s.stall_current_a;
  EXPECT_FALSE(datasheet_problem(s).empty());
}

TEST(DatasheetMotor, ScenarioTakesTheSheetAndKeysWrittenOverIt) {
  const std::string sheet = "[plant.datasheet]\nrated_voltage_v = 12.0\nstall_torque_nm = 0.08\nstall_current_a = 4.0\n"
                            "no_load_speed_rpm = 5000.0\nno_load_current_a = 0.05\nrotor_inertia_kgm2 = 5e-6\n";
  const Scenario sc = load_scenario_string(std::string(kLoop) + "[plant]\nhub_mass_kg = 0.0\ncoulomb_smoothing_rad_per_s = 1.0\n" + sheet, "sheet");
  EXPECT_TRUE(sc.has_datasheet);
  EXPECT_DOUBLE_EQ(sc.motor.resistance_ohm, 3.0);
  EXPECT_DOUBLE_EQ(sc.motor.torque_constant_nm_per_a, 0.02);
  EXPECT_DOUBLE_EQ(sc.motor.inertia_kgm2, 5e-6);
  const Scenario over = load_scenario_string(std::string(kLoop) + "[plant]\nresistance_ohm = 2.5\nhub_mass_kg = 0.0\ncoulomb_smoothing_rad_per_s = 1.0\n" + sheet, "sheet");
  EXPECT_DOUBLE_EQ(over.motor.resistance_ohm, 2.5);
  EXPECT_THROW((void)load_scenario_string(std::string(kLoop) + "[plant.datasheet]\nstall_torque_nm = 0.08\n", "s"),
               ConfigError);
}

TEST(NominalPlant, LqrAndEnergyUseTheScenariosOwnMotor) {
  const Scenario qube = load_scenario_string(std::string(kLoop) + "[plant]\nattachment = \"disk\"\n", "qube");
  const Scenario srv = load_scenario_string(std::string(kLoop) + "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n", "srv");
  // The QUBE's nominal is the preset without attachment, as the paper's LQR.
  EXPECT_DOUBLE_EQ(qube.nominal.inertia_kgm2, qube_servo_2_inertia_kgm2(Attachment::none));
  const LqrParameters<double> paper = nominal_lqr(LqrWeights<double>{}, "paper");
  EXPECT_EQ(qube.controllers[2].lqr()->gains.gain, paper.gain);
  // The SRV02's LQR is designed on the SRV02 (no disc), and Eq. 40 uses its R and output-side k_m.
  const LqrParameters<double>& g = srv.controllers[2].lqr()->gains;
  EXPECT_LT(rel(g.nominal_a_per_s, srv.nominal.first_order_a_per_s()), 1e-12);
  EXPECT_LT(rel(g.nominal_b, srv.nominal.first_order_b_rad_per_s2_per_v()), 1e-12);
  EXPECT_DOUBLE_EQ(srv.loop_settings().nominal_resistance_ohm, 2.6);
  EXPECT_DOUBLE_EQ(srv.loop_settings().nominal_backemf_v_s_per_rad, 70 * 7.68e-3);
}

TEST(NominalPlant, ADesignPlantTableReplacesTheDesignModelAndNothingElse) {
  const std::string srv = std::string(kLoop) + "[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n";
  const Scenario own = load_scenario_string(srv, "own");
  // Designed on the QUBE (the paper's LQR) while the SRV02 runs: the gain and Eq. 40's R, k_m are the QUBE's.
  const Scenario qube = load_scenario_string(srv + "[design_plant]\npreset = \"qube-servo-2\"\n", "design");
  EXPECT_TRUE(qube.has_design_plant);
  EXPECT_FALSE(own.has_design_plant);
  EXPECT_EQ(qube.controllers[2].lqr()->gains.gain, nominal_lqr(LqrWeights<double>{}, "paper").gain);
  EXPECT_EQ(qube.nominal.inertia_kgm2, preset_nominal_plant(PlantPreset::qube_servo_2).inertia_kgm2);
  EXPECT_EQ(qube.loop_settings().nominal_resistance_ohm, QubeServo2::resistance_ohm);
  EXPECT_EQ(qube.motor.inertia_kgm2, own.motor.inertia_kgm2);  // the plant that runs is unchanged
  // Its keys are [plant]'s: written over its preset, an attachment only when written.
  const Scenario disc = load_scenario_string(srv + "[design_plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n", "d");
  EXPECT_EQ(disc.nominal.inertia_kgm2, own.motor.inertia_kgm2);
  const Scenario same = load_scenario_string(srv + "[design_plant]\npreset = \"srv02-high-gear\"\n", "s");
  EXPECT_EQ(same.nominal.inertia_kgm2, own.nominal.inertia_kgm2);
  EXPECT_EQ(same.controllers[2].lqr()->gains.gain, own.controllers[2].lqr()->gains.gain);
  for (const std::string bad : {"resistance_ohm = -1.0\n", "inertia_typo = 1.0\n", "[[design_plant.schedule]]\nat_s = 1.0\n",
                                "backlash_rad = 0.01\n", "gear_stiffness_nm_per_rad = 10.0\n",
                                "[design_plant.datasheet]\nstall_torque_nm = 0.08\n"}) {
    try {
      (void)load_scenario_string(srv + "[design_plant]\n" + bad, "bad");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("design_plant"), std::string::npos) << e.what();
    }
  }
}

TEST(NominalPlant, PaperCasesKeepTheDirectDrivePlantBitForBit) {
  for (const char* name : {"case-1-1", "case-1-2", "case-2-1", "case-2-2"}) {
    const Scenario sc = load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml");
    const MotorParameters<double> want = qube_servo_2<double>(sc.attachment);
    EXPECT_EQ(sc.motor.inertia_kgm2, want.inertia_kgm2) << name;
    EXPECT_EQ(sc.motor.torque_constant_nm_per_a, want.torque_constant_nm_per_a) << name;
    EXPECT_EQ(sc.motor.backemf_constant_v_s_per_rad, want.backemf_constant_v_s_per_rad) << name;
    EXPECT_EQ(sc.motor.viscous_friction_nm_s_per_rad, want.viscous_friction_nm_s_per_rad) << name;
    EXPECT_EQ(sc.motor.coulomb_friction_nm, want.coulomb_friction_nm) << name;
    EXPECT_EQ(sc.motor.voltage_limit_v, want.voltage_limit_v) << name;
    EXPECT_FALSE(sc.has_terminal_voltage()) << name;
    EXPECT_EQ(sc.loop_settings().nominal_resistance_ohm, QubeServo2::resistance_ohm);
    EXPECT_EQ(sc.loop_settings().nominal_backemf_v_s_per_rad, QubeServo2::backemf_constant_v_s_per_rad);
    // The paper's nominal model as it was written before the scenario's own plant was used.
    const double jn = qube_servo_2_inertia_kgm2(Attachment::none);
    const double an = QubeServo2::torque_constant_nm_per_a * QubeServo2::backemf_constant_v_s_per_rad /
                      (jn * QubeServo2::resistance_ohm);
    const double bn = QubeServo2::torque_constant_nm_per_a / (jn * QubeServo2::resistance_ohm);
    for (const ControllerSpec& c : sc.controllers)
      if (const LqrSpec* lqr = c.lqr()) {
        EXPECT_EQ(lqr->gains.nominal_a_per_s, an) << name;
        EXPECT_EQ(lqr->gains.nominal_b, bn) << name;
      }
  }
}

}  // namespace
