// Tests of dcservo/closed_loop.hpp through the paper cases: PID and LQR on the
// four scenarios/paper/*.toml (bounded error, voltage within the limit, float
// agrees with double, figures equal to what the trace implies), and the loop
// order of docs/model.md §4 by an independent step-by-step reproduction;
// `run` (one dispatch) and a shared reference table give the records `step` gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo {
namespace {

using io::ControllerType;

std::string paper_case(const std::string& id) {
  return std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/case-" + id + ".toml";
}

class PaperCase : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperCase, PidAndLqrTrackWithinTheLimit) {
  const io::Scenario sc = io::load_scenario_file(paper_case(GetParam()));
  const double vmax = sc.motor.voltage_limit_v;
  int checked = 0;
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    const auto type = sc.controllers[n].type();
    if (type != ControllerType::pid && type != ControllerType::lqr) continue;
    ++checked;
    SCOPED_TRACE(sc.name + " / " + sc.controllers[n].name);
    const io::ControllerResult d = io::run_controller<double>(sc, n);
    const io::ControllerResult f = io::run_controller<float>(sc, n);
    const Figures& fd = d.figures;

    // Bounded error: LQR within 1.5°, PID within 5° at every sample (docs/model.md §3 references: ±90°).
    EXPECT_LT(fd.max_abs_error_deg, type == ControllerType::lqr ? 1.5 : 5.0);
    EXPECT_LT(fd.rms_error_deg, type == ControllerType::lqr ? 0.5 : 2.5);
    EXPECT_EQ(fd.fault_count, 0u);
    EXPECT_EQ(fd.samples, 10000u);

    // The applied voltage never exceeds the limit and is the clamped command.
    const auto& v = d.trace.column("voltage_v");
    const auto& cmd = d.trace.column("voltage_cmd_v");
    ASSERT_EQ(v.size(), 10000u);
    for (std::size_t k = 0; k < v.size(); ++k) {
      ASSERT_TRUE(std::isfinite(v[k]));
      ASSERT_LE(std::abs(v[k]), vmax) << "k = " << k;
      ASSERT_EQ(v[k], std::clamp(cmd[k], -vmax, vmax)) << "k = " << k;
    }

    // The figures are what the trace implies (docs/model.md §9).
    const auto& err = d.trace.column("true_error_deg");
    const auto& wm = d.trace.column("omega_meas_rad_per_s");
    double sum_sq = 0, max_abs = 0, paper = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      sum_sq += err[k] * err[k];
      max_abs = std::max(max_abs, std::abs(err[k]));
      paper += v[k] * (v[k] - 0.042 * wm[k]) / 8.4 * sc.sample_time_s;
    }
    EXPECT_NEAR(fd.rms_error_deg, std::sqrt(sum_sq / v.size()), 1e-9 * (1 + fd.rms_error_deg));
    EXPECT_NEAR(fd.max_abs_error_deg, max_abs, 1e-9);
    EXPECT_NEAR(fd.energy_paper_j, paper, 1e-12 + 1e-9 * std::abs(paper));
    EXPECT_DOUBLE_EQ(fd.energy_electrical_j, d.trace.column("energy_electrical_j").back());
    EXPECT_DOUBLE_EQ(fd.energy_paper_j, d.trace.column("energy_paper_j").back());

    // float and double agree closely.
    EXPECT_NEAR(f.figures.rms_error_deg, fd.rms_error_deg, 0.02 * fd.rms_error_deg + 2e-3);
    EXPECT_NEAR(f.figures.max_abs_error_deg, fd.max_abs_error_deg, 0.02 * fd.max_abs_error_deg + 5e-3);
    EXPECT_NEAR(f.figures.energy_electrical_j, fd.energy_electrical_j, 0.02 * std::abs(fd.energy_electrical_j) + 1e-4);
    EXPECT_NEAR(f.figures.mean_abs_voltage_v, fd.mean_abs_voltage_v, 0.01 * fd.mean_abs_voltage_v + 1e-4);
  }
  EXPECT_EQ(checked, 2);
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperCase, ::testing::Values("1-1", "1-2", "2-1", "2-2"),
                         [](const auto& param_info) { return "case_" + std::string(param_info.param).replace(1, 1, "_"); });

// On the sine the disk (more inertia than the nominal model the LQR assumes) makes
// the error and the energy larger: a relation between cases, not a golden number.
TEST(PaperCases, DiskSlowsTheResponse) {
  const io::Scenario light = io::load_scenario_file(paper_case("2-1"));
  const io::Scenario heavy = io::load_scenario_file(paper_case("2-2"));
  for (std::size_t n = 0; n < light.controllers.size(); ++n) {
    if (light.controllers[n].type() != ControllerType::lqr) continue;
    const auto a = io::run_controller<double>(light, n, false).figures;
    const auto b = io::run_controller<double>(heavy, n, false).figures;
    EXPECT_GT(b.max_abs_error_deg, a.max_abs_error_deg);
    EXPECT_GT(b.energy_electrical_j, a.energy_electrical_j);  // docs/model.md §9: energy rises with the attachment
  }
}

// docs/model.md §4, reproduced by hand with copies of the same parts: sensor sampled
// before the plant step, reference at t_k, v = clamp(v_cmd), and the controller
// given the applied v(k−1), never the command. An SMC with a large ρ saturates
// often, and its estimator uses v(k−1), so passing the command would show.
TEST(ClosedLoopOrder, MatchesSpecSection4StepByStep) {
  LoopSettings<double> settings;
  settings.duration_s = 1.0;
  settings.motor = qube_servo_2<double>(Attachment::disk);
  EncoderSensor<double> sensor;
  const Reference<double> reference = paper_sine<double>();
  SlidingModeParameters<double> smc;
  smc.mode = SwitchingGainMode::fixed;
  smc.rho = 3000.0;
  const SlidingModeController<double> controller(smc);
  ClosedLoop<double> loop(settings, sensor, reference, controller);

  DcMotor<double> motor = loop.motor();  // same parameters, substeps and integrator
  EncoderSensor<double> my_sensor = sensor;
  SlidingModeController<double> mine = controller, with_command = controller;
  double previous_v = 0.0, previous_cmd = 0.0;
  int saturated = 0, command_differs = 0;
  for (std::uint64_t k = 0; !loop.done(); ++k) {
    const double t = double(k) * settings.sample_time_s;
    const MotorState<double> truth = motor.state();
    const Measurement<double> m = my_sensor.sample(truth, settings.sample_time_s);
    const ReferenceSample<double> ref = reference.evaluate(t);
    const double cmd = mine.update({m, ref, previous_v, settings.sample_time_s});
    const double wrong = with_command.update({m, ref, previous_cmd, settings.sample_time_s});
    const LimitedVoltage<double> v = limit_voltage(cmd, settings.motor.voltage_limit_v);
    const SampleRecord<double> r = loop.step();
    ASSERT_EQ(r.t_s, t);
    ASSERT_EQ(r.theta_rad, truth.angle_rad) << "k = " << k;
    ASSERT_EQ(r.omega_rad_per_s, truth.velocity_rad_per_s) << "k = " << k;
    ASSERT_EQ(r.theta_meas_rad, m.angle_rad) << "k = " << k;
    ASSERT_EQ(r.omega_meas_rad_per_s, m.velocity_rad_per_s) << "k = " << k;
    ASSERT_EQ(r.theta_ref_rad, ref.angle_rad);
    ASSERT_EQ(r.voltage_cmd_v, cmd) << "k = " << k;
    ASSERT_EQ(r.voltage_v, v.voltage_v) << "k = " << k;
    ASSERT_EQ(r.b_hat, mine.signals().b_hat) << "k = " << k;
    motor.step(v.voltage_v, settings.sample_time_s);
    ASSERT_EQ(r.energy_electrical_j, motor.energy().electrical_j);
    saturated += v.saturated;
    command_differs += wrong != cmd;
    previous_v = v.voltage_v;
    previous_cmd = cmd;
  }
  EXPECT_GT(saturated, 50) << "the test needs saturation to tell v(k−1) from v_cmd(k−1)";
  EXPECT_GT(command_differs, 50) << "feeding the command would have been visible";
}

// A change takes effect from the first sample at or after its time (docs/model.md §1),
// and θ, ω stay continuous across it: up to and including that sample the run is
// identical to one without the change, after it the heavier rotor moves differently.
TEST(ClosedLoopSchedule, ChangeAppliesAtFirstSampleAtOrAfterItsTime) {
  for (const auto& [at, first_k] : {std::pair{0.05, 50}, std::pair{0.0505, 51}, std::pair{0.0, 0}}) {
    LoopSettings<double> settings;
    settings.duration_s = 0.1;
    settings.motor = qube_servo_2<double>(Attachment::none);
    const std::vector<PlantChange<double>> schedule = {{at, qube_servo_2<double>(Attachment::disk)}};
    ClosedLoop<double> loop(settings, IdealSensor<double>(), paper_ramp<double>(), PidController<double>(),
                            schedule);
    ClosedLoop<double> unchanged(settings, IdealSensor<double>(), paper_ramp<double>(), PidController<double>());
    const double b_light = settings.motor.first_order_b_rad_per_s2_per_v();
    const double b_heavy = schedule[0].parameters.first_order_b_rad_per_s2_per_v();
    for (int k = 0; !loop.done(); ++k) {
      const auto r = loop.step();
      const auto u = unchanged.step();
      ASSERT_EQ(r.b_true, k < first_k ? b_light : b_heavy) << "at_s = " << at << ", k = " << k;
      if (k <= first_k) {
        ASSERT_EQ(r.theta_rad, u.theta_rad) << "at_s = " << at << ", k = " << k;
        ASSERT_EQ(r.omega_rad_per_s, u.omega_rad_per_s) << "at_s = " << at << ", k = " << k;
      } else if (k > first_k + 1) {
        ASSERT_NE(r.omega_rad_per_s, u.omega_rad_per_s) << "at_s = " << at << ", k = " << k;
      }
    }
  }
}

// PID's anti-windup reads the voltage limit in force at each sample: after a
// scheduled drop of V_max from 5 V to 1.5 V the integral is held exactly when the
// output with the new integral would exceed 1.5 V and the error drives it out,
// including samples where it is below the old 5 V (a stale copy of the limit
// would integrate there).
TEST(ClosedLoopSchedule, PidAntiWindupFollowsAScheduledVoltageLimit) {
  LoopSettings<double> settings;
  settings.duration_s = 3.0;
  settings.motor = qube_servo_2<double>(Attachment::disk);
  settings.integrator = Integrator::exact_zoh;
  MotorParameters<double> dropped = settings.motor;
  dropped.voltage_limit_v = 1.5;
  const std::vector<PlantChange<double>> schedule = {{1.0, dropped}};
  PidParameters<double> p;
  p.anti_windup = true;
  ReferenceComponent<double> sine;  // fast enough that PID needs more than 1.5 V
  sine.type = ReferenceKind::sine;
  sine.amplitude_rad = 1.5;
  sine.frequency_hz = 3.0;
  ClosedLoop<double> loop(settings, IdealSensor<double>(), Reference<double>(sine), PidController<double>(p), schedule);
  const auto integral = [&] { return std::get<PidController<double>>(loop.controller().variant()).integral(); };
  int held_below_old_limit = 0, held = 0;
  while (!loop.done()) {
    const double before = integral();
    const auto r = loop.step();
    const double limit = loop.motor().parameters().voltage_limit_v;
    const double e1 = r.e1_rad, e2 = r.e2_rad_per_s;
    const double v_new = p.kp * e1 + p.kd * e2 + p.ki * (before + e1 * settings.sample_time_s);
    const bool expect_held = std::abs(v_new) > limit && v_new * e1 * p.ki > 0.0;
    ASSERT_EQ(integral(), expect_held ? before : before + e1 * settings.sample_time_s)
        << "t = " << r.t_s << ", limit " << limit << ", v " << v_new;
    held += expect_held;
    if (expect_held && r.t_s >= 1.0 && std::abs(v_new) <= 5.0) ++held_below_old_limit;
  }
  EXPECT_GT(held, 0);
  EXPECT_GT(held_below_old_limit, 100) << held << " held samples in all";
}

// A loop with sample-time jitter, a schedule, sensor faults, an encoder and
// the adaptive SMC: the configuration where most of step 0–5 is exercised.
const SensorFault kBusyFaults[] = {{300, 10, SensorFaultKind::nan}, {900, 5, SensorFaultKind::stuck},
                                   {1200, 1, SensorFaultKind::glitch, FaultSignal::both, 0.01}};
ClosedLoop<double> busy_loop(std::span<const PlantChange<double>> schedule) {
  LoopSettings<double> settings;
  settings.duration_s = 2.0;
  settings.motor = qube_servo_2<double>(Attachment::none);
  settings.integrator = Integrator::exact_zoh;
  settings.jitter_s = 1e-4;
  settings.jitter_seed = 7;
  return ClosedLoop<double>(settings, EncoderSensor<double>(), paper_sine<double>(),
                            SlidingModeController<double>(SlidingModeParameters<double>{}), schedule, kBusyFaults);
}

void expect_same_record(const SampleRecord<double>& a, const SampleRecord<double>& b, std::size_t k) {
  const auto va = signal_values(a), vb = signal_values(b);
  for (std::size_t j = 0; j < va.size(); ++j)
    ASSERT_TRUE(va[j] == vb[j] || (std::isnan(va[j]) && std::isnan(vb[j])))
        << kSignalNames[j] << " at k = " << k << ": " << va[j] << " vs " << vb[j];
}

TEST(ClosedLoopRun, OneDispatchAndASharedReferenceTableGiveTheRecordsOfStep) {
  const std::vector<PlantChange<double>> schedule = {{0.7, qube_servo_2<double>(Attachment::disk)}};
  ClosedLoop<double> stepped = busy_loop(schedule);
  std::vector<SampleRecord<double>> expected;
  while (!stepped.done()) expected.push_back(stepped.step());
  ASSERT_EQ(expected.size(), 2000u);
  auto flagged = [&expected](std::uint32_t flag) {
    return std::count_if(expected.begin(), expected.end(), [flag](const auto& r) { return (r.faults & flag) != 0; });
  };
  EXPECT_EQ(flagged(kFaultNonFiniteMeasurement), 10);
  EXPECT_EQ(flagged(kFaultStuckMeasurement), 5);
  EXPECT_EQ(flagged(kFaultGlitchMeasurement), 1);
  EXPECT_EQ(flagged(kFaultSampleJitter), 1999);

  std::vector<ReferenceSample<double>> table(stepped.sample_count());
  tabulate(paper_sine<double>(), stepped.settings().sample_time_s, std::span<ReferenceSample<double>>(table));
  for (const bool with_table : {false, true}) {
    SCOPED_TRACE(with_table ? "run with a reference table" : "run");
    ClosedLoop<double> loop = busy_loop(schedule);
    if (with_table) loop.use_reference_table(table);
    std::size_t k = 0;
    const Figures f = loop.run([&](const SampleRecord<double>& r) { expect_same_record(r, expected[k], k); ++k; });
    EXPECT_EQ(k, expected.size());
    EXPECT_EQ(f.rms_error_deg, stepped.figures().rms_error_deg);
    EXPECT_EQ(f.mean_b_error_pct, stepped.figures().mean_b_error_pct);
  }
}

TEST(ClosedLoopRun, ASinkThatReturnsFalseEndsTheRun) {
  ClosedLoop<double> loop = busy_loop({});
  std::size_t seen = 0;
  const Figures f = loop.run([&seen](const SampleRecord<double>&) { return ++seen < 25; });
  EXPECT_EQ(seen, 25u);
  EXPECT_EQ(f.samples, 25u);
  EXPECT_EQ(loop.sample_index(), 25u);
}

// The estimate figures use 100/|A| kept until A changes: across a schedule
// change they still equal the formulas of docs/model.md §9 on the trace.
TEST(ClosedLoopRun, EstimateFiguresEqualTheFormulasAcrossAChangeOfTheTruth) {
  const std::vector<PlantChange<double>> schedule = {{0.7, qube_servo_2<double>(Attachment::disk)}};
  ClosedLoop<double> loop = busy_loop(schedule);
  double sum_ea = 0, sum_eb = 0, half_ea = 0, paper = 0;
  std::size_t n = 0, half = 0, changes = 0;
  double last_a = 0;
  const double km = loop.settings().nominal_backemf_v_s_per_rad, r_ohm = loop.settings().nominal_resistance_ohm;
  const double ts = loop.settings().sample_time_s;
  const Figures f = loop.run([&](const SampleRecord<double>& r) {
    const double ea = 100.0 * std::abs(r.a_hat_per_s - r.a_true_per_s) / std::abs(r.a_true_per_s);
    const double eb = 100.0 * std::abs(r.b_hat - r.b_true) / std::abs(r.b_true);
    sum_ea += ea;
    sum_eb += eb;
    if (2 * n >= 2000) { half_ea += ea; ++half; }
    paper += r.voltage_v * (r.voltage_v - km * r.omega_meas_rad_per_s) / r_ohm * ts;
    changes += n > 0 && r.a_true_per_s != last_a;
    last_a = r.a_true_per_s;
    ++n;
  });
  EXPECT_EQ(changes, 1u);
  EXPECT_NEAR(f.mean_a_error_pct, sum_ea / double(n), 1e-12 * f.mean_a_error_pct);
  EXPECT_NEAR(f.mean_b_error_pct, sum_eb / double(n), 1e-12 * f.mean_b_error_pct);
  EXPECT_NEAR(f.estimate_error_a_pct, half_ea / double(half), 1e-12 * f.estimate_error_a_pct);
  EXPECT_NEAR(f.energy_paper_j, paper, 1e-12 * std::abs(paper));
}

}  // namespace
}  // namespace dcservo
