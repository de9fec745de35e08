// Tests of identification.hpp against known truth: the round trip
// identify(excite(plant)) on a lab motor (disk, Coulomb friction, load,
// 2048-count encoder with 1-count noise, inductance, current noise); the
// coverage of the 95 % intervals over seeded logs; a closed-loop PID log;
// the warnings for data that cannot separate parameters; plant.toml loads.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <tuple>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;
using namespace dcservo::io;

constexpr double kCount = 2.0 * std::numbers::pi / 2048.0;

std::string lab_motor(const std::string& attachment, double coulomb_nm, double load_nm, std::uint64_t noise_seed,
                      double duration_s = 10.0, int substeps = 10) {
  return "substeps = " + std::to_string(substeps) + "\nname = \"lab motor\"\nduration_s = " + std::to_string(duration_s) +
         "\n[plant]\nattachment = \"" + attachment + "\"\ncoulomb_friction_nm = " + std::to_string(coulomb_nm) +
         "\nload_torque_nm = " + std::to_string(load_nm) +
         "\n[sensor]\nmodel = \"encoder\"\ncounts_per_rev = 2048\nnoise_std_rad = " + std::to_string(kCount) +
         "\nnoise_seed = " + std::to_string(noise_seed) + "\n[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
}

/// Writes the log as CSV and reads it back, as the CLI sees it (counts, not angles).
MotorLog through_csv(const MotorLog& log) {
  std::stringstream s;
  write_motor_log(s, log);
  return parse_motor_log(s, "log");
}

double rel(double estimate, double truth) { return std::abs(estimate - truth) / std::abs(truth); }

TEST(Identification, RoundTripOnAPrbsLogWithFrictionLoadAndNoise) {
  const Scenario sc = load_scenario_string(lab_motor("disk", 4e-4, 2e-4, 7), "lab");
  ExcitationOptions ex;
  ex.duration_s = 10.0;
  ex.current_noise_a = 0.01;
  ex.seed = 3;
  const MotorLog log = through_csv(excite(sc, ex));
  const Identification id = identify(log);
  const FirstOrderTruth truth = first_order_truth(sc.motor);
  EXPECT_LT(rel(id.a_per_s.value, truth.a_per_s), 0.005) << id.a_per_s.value << " vs " << truth.a_per_s;
  EXPECT_LT(rel(id.b_rad_per_s2_per_v.value, truth.b_rad_per_s2_per_v), 0.005);
  EXPECT_LT(rel(id.coulomb_rad_per_s2.value, truth.coulomb_rad_per_s2), 0.05);
  EXPECT_LT(rel(id.load_rad_per_s2.value, truth.load_rad_per_s2), 0.05);
  EXPECT_GE(id.fit_percent, 98.0);
  EXPECT_GT(id.reversals, 20);
  EXPECT_TRUE(id.warnings.empty()) << id.warnings.front();
  // The equation-error start alone is much rougher: the output-error stage does the work.
  EXPECT_GT(id.iterations, 1);
}

TEST(Identification, PlantTomlLoadsAsAScenarioPlantWithTheTrueInertiaAndFriction) {
  const Scenario sc = load_scenario_string(lab_motor("disk", 4e-4, 2e-4, 7), "lab");
  ExcitationOptions ex;
  ex.seed = 5;
  const Identification id = identify(through_csv(excite(sc, ex)));
  std::vector<std::string> warnings;
  const MotorParameters<double> m = identified_motor(id, PlantConstants{}, &warnings);
  const std::string text = "name = \"identified\"\n" + plant_toml(m) +
                           "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
  const Scenario loaded = load_scenario_string(text, "plant.toml");
  EXPECT_LT(rel(loaded.motor.inertia_kgm2, sc.motor.inertia_kgm2), 0.005);
  EXPECT_LT(rel(loaded.motor.coulomb_friction_nm, sc.motor.coulomb_friction_nm), 0.05);
  EXPECT_LT(rel(loaded.motor.load_torque_nm, sc.motor.load_torque_nm), 0.05);
  EXPECT_LT(rel(loaded.motor.first_order_a_per_s(), sc.motor.first_order_a_per_s()), 0.005);
}

// 95 % intervals contain the truth in at least 90 % of 100 seeded logs (each
// parameter counted on its own). Short (4 s) logs keep the test fast. The
// truth is integrated with 40 RK4 substeps: at 10 the step is too coarse for
// the tanh friction near ω = 0 (h·τ_c/(ω_ε J) ≈ 1.9), and that integration
// error, not noise, then dominates the estimates' spread.
TEST(Identification, IntervalsCoverTheTruth) {
  const int runs = 100;
  const double kCoverageSeconds = 4.0;
  int covered[4] = {0, 0, 0, 0};
  for (int n = 0; n < runs; ++n) {
    const Scenario sc = load_scenario_string(lab_motor("disk", 4e-4, 2e-4, 100 + n, kCoverageSeconds, 40), "lab");
    ExcitationOptions ex;
    ex.duration_s = kCoverageSeconds;
    ex.seed = 1000 + n;
    const Identification id = identify(through_csv(excite(sc, ex)));
    const FirstOrderTruth t = first_order_truth(sc.motor);
    const IdentifiedValue* v[4] = {&id.a_per_s, &id.b_rad_per_s2_per_v, &id.coulomb_rad_per_s2, &id.load_rad_per_s2};
    const double truth[4] = {t.a_per_s, t.b_rad_per_s2_per_v, t.coulomb_rad_per_s2, t.load_rad_per_s2};
    for (int i = 0; i < 4; ++i) covered[i] += std::abs(v[i]->value - truth[i]) <= v[i]->ci95 ? 1 : 0;
    if (std::getenv("DCSERVO_TEST_VERBOSE")) std::printf("z %8.3f %8.3f %8.3f %8.3f lags %d\n", (v[0]->value - truth[0]) / v[0]->ci95 * 1.96, (v[1]->value - truth[1]) / v[1]->ci95 * 1.96, (v[2]->value - truth[2]) / v[2]->ci95 * 1.96, (v[3]->value - truth[3]) / v[3]->ci95 * 1.96, id.newey_west_lags);
  }
  std::printf("coverage over %d logs: A %d, B %d, C %d, d %d\n", runs, covered[0], covered[1], covered[2], covered[3]);
  for (int i = 0; i < 4; ++i) EXPECT_GE(covered[i], int(std::ceil(0.9 * runs))) << "parameter " << i;
}

TEST(Identification, ClosedLoopPidOnThePaperSineGivesAAndBWithinTenPercent) {
  std::string text = lab_motor("disk", 0.0, 0.0, 1);
  Scenario sc = load_scenario_string(text, "pid");
  const ControllerResult run = run_controller<double>(sc, 0);
  MotorLog log;
  log.time_s = run.trace.column("t_s");
  log.voltage_v = run.trace.column("voltage_v");
  log.angle_rad = run.trace.column("theta_meas_rad");
  for (double& a : log.angle_rad) a += 0.5 * kCount;  // middle of the count, as the CSV reader does
  log.sample_time_s = sc.sample_time_s;
  validate_motor_log(log, "pid");
  const Identification id = identify(log);
  const FirstOrderTruth truth = first_order_truth(sc.motor);
  EXPECT_LT(rel(id.a_per_s.value, truth.a_per_s), 0.10) << id.a_per_s.value << " vs " << truth.a_per_s;
  EXPECT_LT(rel(id.b_rad_per_s2_per_v.value, truth.b_rad_per_s2_per_v), 0.10)
      << id.b_rad_per_s2_per_v.value << " vs " << truth.b_rad_per_s2_per_v;
}

TEST(Identification, ARunThatNeverReversesFixesCoulombAndSaysSo) {
  const Scenario sc = load_scenario_string(lab_motor("disk", 4e-4, 0.0, 1, 3.0), "lab");
  MotorLog log;
  log.sample_time_s = sc.sample_time_s;
  DcMotor<double> motor(sc.motor, sc.substeps);
  for (int k = 0; k < 3000; ++k) {
    const double v = 2.0 + (k / 200 % 2 == 0 ? 1.0 : 0.0);  // always forwards, speed steps up and down
    log.time_s.push_back(k * 1e-3);
    log.voltage_v.push_back(v);
    log.angle_rad.push_back(motor.state().angle_rad);
    motor.step(v, 1e-3);
  }
  const Identification id = identify(log);
  EXPECT_FALSE(id.coulomb_rad_per_s2.identified);
  ASSERT_FALSE(id.warnings.empty());
  EXPECT_NE(id.warnings.front().find("never reverses"), std::string::npos) << id.warnings.front();
  // C + d together is still the truth's.
  const FirstOrderTruth t = first_order_truth(sc.motor);
  EXPECT_LT(rel(id.load_rad_per_s2.value, t.coulomb_rad_per_s2 + t.load_rad_per_s2), 0.05);
}

TEST(Identification, ConstantSpeedCannotTellTheInertia) {
  const Scenario sc = load_scenario_string(lab_motor("disk", 0.0, 0.0, 1, 3.0), "lab");
  MotorLog log;
  log.sample_time_s = sc.sample_time_s;
  MotorParameters<double> p = sc.motor;
  DcMotor<double> motor(p, sc.substeps);
  MotorState<double> steady;
  steady.velocity_rad_per_s = 2.0 * p.first_order_b_rad_per_s2_per_v() / p.first_order_a_per_s();
  steady.current_a = (2.0 - p.backemf_constant_v_s_per_rad * steady.velocity_rad_per_s) / p.resistance_ohm;
  motor.reset(steady);
  for (int k = 0; k < 3000; ++k) {
    const double v = 2.0 + (k % 2 == 0 ? 1e-3 : -1e-3);  // constant speed, a voltage that barely changes
    log.time_s.push_back(k * 1e-3);
    log.voltage_v.push_back(v);
    log.angle_rad.push_back(motor.state().angle_rad);
    motor.step(v, 1e-3);
  }
  const Identification id = identify(log);
  bool said = false;
  for (const auto& w : id.warnings) said = said || w.find("separate A and B") != std::string::npos;
  EXPECT_TRUE(said);
}

/// A board's log: steps of 16–23 ms (whole milliseconds, seeded), a signed 8-bit duty of
/// a 12 V supply, the angle of ω̇ = −A ω + B v integrated exactly over each interval.
std::string board_log(double a, double b, std::size_t rows, std::size_t gap_row = 0, std::size_t back_row = 0) {
  std::mt19937_64 g(11);
  std::ostringstream s;
  s << "t_s,duty,angle_rad\n" << std::setprecision(17);
  double t = 0.0, w = 0.0, theta = 0.0;
  int duty = 255;
  for (std::size_t k = 0; k < rows; ++k) {
    if (k % 7 == 0) duty = (g() >> 63) ? 255 : -255;
    if (k % 23 == 0) duty /= 2;
    const double v = duty / 255.0 * 12.0;
    s << t << ',' << duty << ',' << theta << '\n';
    double dt = double(16 + int(g() % 8)) * 1e-3;
    if (k + 3 == gap_row) dt = 0.2;
    if (k + 3 == back_row) dt = -0.001;
    const double e = std::exp(-a * dt), phi = (1.0 - e) / a, u = b * v;
    theta += w * phi + u * (dt - phi) / a;
    w = w * e + u * phi;
    t += dt;
  }
  return s.str();
}

TEST(Identification, UnevenBoardStepsAndADutyColumnGiveTheTruth) {
  std::istringstream in(board_log(20.0, 150.0, 1200));
  LogReadOptions read;
  read.duty_column = "duty";
  read.duty_full_scale = 255.0;
  read.supply_voltage_v = 12.0;
  read.voltage_limit_v = 12.0;
  const MotorLog log = parse_motor_log(in, "board", read);
  EXPECT_FALSE(log.even);
  EXPECT_NEAR(log.step_min_s, 0.016, 1e-9);
  EXPECT_NEAR(log.step_max_s, 0.023, 1e-9);
  IdentificationOptions o;
  o.electrical_time_constant_s = 0.0;
  const Identification id = identify(log, o);
  EXPECT_LT(rel(id.a_per_s.value, 20.0), 0.01) << id.a_per_s.value;
  EXPECT_LT(rel(id.b_rad_per_s2_per_v.value, 150.0), 0.01) << id.b_rad_per_s2_per_v.value;
  EXPECT_GT(id.fit_percent, 99.0);
  EXPECT_FALSE(id.even_steps);
  const nlohmann::json j = identification_json(id);
  EXPECT_NEAR(j["time_step"]["jitter_s"].get<double>(), 0.007, 1e-9);
}

TEST(Identification, AGapOrTimeGoingBackIsRefusedByRow) {
  LogReadOptions read;
  read.duty_column = "duty";
  read.supply_voltage_v = 12.0;
  read.voltage_limit_v = 12.0;
  for (const auto& [gap, back, what] : {std::tuple{std::size_t(40), std::size_t(0), "gap"},
                                        std::tuple{std::size_t(0), std::size_t(50), "not increasing"}}) {
    std::istringstream in(board_log(20.0, 150.0, 300, gap, back));
    try {
      (void)parse_motor_log(in, "board", read);
      ADD_FAILURE() << what;
    } catch (const LogError& e) {
      const std::string row = "row " + std::to_string(gap ? gap : back);
      EXPECT_NE(std::string(e.what()).find(row), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  std::istringstream no_supply(board_log(20.0, 150.0, 300));
  read.supply_voltage_v = 0.0;
  EXPECT_THROW((void)parse_motor_log(no_supply, "board", read), LogError);
}

TEST(Identification, GearedSrv02RoundTripIsOutputSide) {
  const Scenario sc = load_scenario_string(
      "name = \"srv02\"\n[plant]\npreset = \"srv02-high-gear\"\nattachment = \"disk\"\n"
      "[sensor]\nmodel = \"encoder\"\n[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n",
      "srv02");
  ExcitationOptions ex;
  ex.duration_s = 10.0;
  const MotorLog log = through_csv(excite(sc, ex));
  const PlantConstants k = plant_constants(sc);
  IdentificationOptions o;
  o.electrical_time_constant_s = k.inductance_h / k.resistance_ohm;
  o.backemf_constant_v_s_per_rad = k.output_backemf_constant();
  const Identification id = identify(log, o);
  const FirstOrderTruth truth = first_order_truth(sc.motor);
  EXPECT_LT(rel(id.a_per_s.value, truth.a_per_s), 0.01) << id.a_per_s.value << " vs " << truth.a_per_s;
  EXPECT_LT(rel(id.b_rad_per_s2_per_v.value, truth.b_rad_per_s2_per_v), 0.01)
      << id.b_rad_per_s2_per_v.value << " vs " << truth.b_rad_per_s2_per_v;
  // plant.toml describes the SRV02 (its preset and gear) and loads back to the same output-side A and B.
  std::vector<std::string> warnings;
  const std::string toml = plant_toml(identified_motor(id, k, &warnings), k);
  EXPECT_NE(toml.find("preset = \"srv02-high-gear\""), std::string::npos) << toml;
  EXPECT_NE(toml.find("gear_ratio = 70"), std::string::npos) << toml;
  const Scenario back = load_scenario_string("name = \"back\"\n" + toml + "[[controller]]\ntype = \"pid\"\n", "back");
  EXPECT_LT(rel(back.motor.first_order_a_per_s(), id.a_per_s.value), 1e-6);
  EXPECT_LT(rel(back.motor.first_order_b_rad_per_s2_per_v(), id.b_rad_per_s2_per_v.value), 1e-6);
}


/// A log of `rows` samples at 1 ms, the voltage a ±1 V square wave, the angle from `angle(k)`.
MotorLog synthetic_log(std::size_t rows, const std::function<double(std::size_t)>& angle) {
  MotorLog log;
  for (std::size_t k = 0; k < rows; ++k) {
    log.time_s.push_back(0.001 * double(k));
    log.voltage_v.push_back(k / 25 % 2 == 0 ? 1.0 : -1.0);
    log.angle_rad.push_back(angle(k));
  }
  log.sample_time_s = 0.001;
  validate_motor_log(log, "synthetic");
  return log;
}

TEST(Identification, NonFiniteResultsAreRefusedNotReported) {
  // Angles near 1e300 rad (valid numbers): the fit's sums overflow. Whatever survives, no estimate or
  // interval is reported as a number it is not, and no plant (inertia from B) is made of it.
  const MotorLog log = synthetic_log(400, [](std::size_t k) { return 1e300 * double(k % 7); });
  Identification id;
  try {
    id = identify(log);
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    return;
  }
  for (const IdentifiedValue* v : {&id.a_per_s, &id.b_rad_per_s2_per_v, &id.coulomb_rad_per_s2, &id.load_rad_per_s2}) {
    EXPECT_TRUE(std::isfinite(v->value));
    if (v->identified) EXPECT_TRUE(v->degenerate || (std::isfinite(v->ci95) && v->ci95 > 0.0)) << "± " << v->ci95;
  }
  try {
    const MotorParameters<double> m = identified_motor(id, PlantConstants{});
    FAIL() << "a plant with inertia " << m.inertia_kgm2 << " from B = " << id.b_rad_per_s2_per_v.value;
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite and positive"), std::string::npos) << e.what();
  }
}

TEST(Identification, AnIntervalOfZeroWidthIsReportedAsDegenerate) {
  // The motor never moves while the voltage changes: B = 0 fits exactly, the residuals are zero,
  // and the sandwich covariance is zero: no uncertainty can be told, which is not "exactly known".
  const MotorLog log = synthetic_log(400, [](std::size_t) { return 0.25; });
  const Identification id = identify(log);
  for (const IdentifiedValue* v : {&id.a_per_s, &id.b_rad_per_s2_per_v, &id.coulomb_rad_per_s2, &id.load_rad_per_s2}) {
    if (!v->identified) continue;
    EXPECT_TRUE(v->degenerate || (std::isfinite(v->ci95) && v->ci95 > 0.0))
        << "value " << v->value << " with a ±" << v->ci95 << " interval not flagged";
  }
  const bool any = id.a_per_s.degenerate || id.b_rad_per_s2_per_v.degenerate || id.load_rad_per_s2.degenerate;
  EXPECT_TRUE(any) << "this log has no interval of positive width";
  bool warned = false;
  for (const auto& w : id.warnings) warned = warned || w.find("degenerate") != std::string::npos;
  EXPECT_EQ(warned, any);
  const auto j = identification_json(id);
  if (id.b_rad_per_s2_per_v.degenerate) EXPECT_TRUE(j["b_rad_per_s2_per_v_ci95"].is_null());
}
}  // namespace

// The round trip on friction plants: the identification's C·sign(ω) with sticking at |B v − d| ≤ C is
// the simulator's stick-slip friction with τ_s = τ_c, so identify(excite(plant)) closes for C from 0
// to half the stall torque of the excitation (k_t·V/R at V = 0.6·V_max), ideal sensor, no noise.
TEST(Identification, RoundTripClosesOnStickSlipFrictionPlants) {
  const double amplitude_v = 0.6 * QubeServo2::voltage_limit_v;
  const double stall_nm = QubeServo2::torque_constant_nm_per_a * amplitude_v / QubeServo2::resistance_ohm;
  const std::vector<double> fractions{0.0, 0.05, 0.15, 0.3, 0.5};
  std::vector<FirstOrderTruth> truths;
  std::vector<Identification> ids;
  double largest_c = 0.0;
  for (double f : fractions) {
    const std::string text = "name = \"friction plant\"\nduration_s = 10.0\n[plant]\nattachment = \"disk\"\n"
                             "coulomb_friction_nm = " + std::to_string(f * stall_nm) +
                             "\n[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
    const Scenario sc = load_scenario_string(text, "friction");
    ASSERT_EQ(sc.integrator, Integrator::exact_zoh) << "stick-slip plants take the exact integrator";
    ExcitationOptions ex;
    ex.duration_s = 10.0;
    ex.seed = 11;
    ids.push_back(identify(excite(sc, ex)));
    truths.push_back(first_order_truth(sc.motor));
    largest_c = std::max(largest_c, truths.back().coulomb_rad_per_s2);
  }
  for (std::size_t n = 0; n < fractions.size(); ++n) {
    const Identification& id = ids[n];
    const FirstOrderTruth& t = truths[n];
    if (std::getenv("DCSERVO_TEST_VERBOSE"))
      std::printf("C/stall %.2f: A %.3e B %.3e C %.3e (of largest C)\n", fractions[n], rel(id.a_per_s.value, t.a_per_s),
                  rel(id.b_rad_per_s2_per_v.value, t.b_rad_per_s2_per_v),
                  std::abs(id.coulomb_rad_per_s2.value - t.coulomb_rad_per_s2) / largest_c);
    EXPECT_LT(rel(id.a_per_s.value, t.a_per_s), 1e-3) << "C/stall " << fractions[n];
    EXPECT_LT(rel(id.b_rad_per_s2_per_v.value, t.b_rad_per_s2_per_v), 1e-3) << "C/stall " << fractions[n];
    EXPECT_LT(std::abs(id.coulomb_rad_per_s2.value - t.coulomb_rad_per_s2), 5e-3 * largest_c) << "C/stall " << fractions[n];
  }
  // The plant.toml of the largest friction runs with defaults, on the exact integrator.
  const MotorParameters<double> m = identified_motor(ids.back(), PlantConstants{}, nullptr);
  const Scenario run = load_scenario_string("duration_s = 1.0\n" + plant_toml(m) +
                                                "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n",
                                            "plant.toml");
  EXPECT_EQ(run.integrator, Integrator::exact_zoh);
  EXPECT_EQ(run.motor.friction_model, FrictionModel::stick_slip);
  EXPECT_GT(run_controller<double>(run, 0, false).figures.samples, 0u);
}
