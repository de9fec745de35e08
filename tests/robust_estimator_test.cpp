// RobustEstimator (robust_estimator.hpp), the parts composed: convergence on
// encoder data with and without load, float against double; its phases on
// faults and glitches; bounded covariance over 10^6 samples without excitation
// (both methods); the load-step guard and the restart on an inertia change in
// open and closed loop, and why ramp data cannot show the disk.
// Each part has its own tests (state_variable_filter_test.cpp, least_squares_test.cpp,
// measurement_screen_test.cpp, outlier_clip_test.cpp, change_detector_test.cpp,
// load_observer_test.cpp, load_step_guard_test.cpp, sample_time_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <cmath>

#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/robust_estimator.hpp"

using namespace dcservo;

namespace {

struct OpenLoopResult {
  double a, b, d, a_true, b_true, d_true;
};

/// Plant driven by a seeded random ±v step sequence (held 20–80 ms), encoder sensor.
template <typename Scalar>
OpenLoopResult run_open_loop(double load_nm, double seconds, bool disk, std::uint64_t seed) {
  MotorParameters<double> m;
  if (disk) m.inertia_kgm2 += QubeServo2::disk_inertia_kgm2;
  m.load_torque_nm = load_nm;
  DcMotor<double> motor(m, 10);
  EncoderSensor<double> encoder;
  RobustEstimator<Scalar> est;
  GaussianNoise rng(seed);
  const double ts = 1e-3;
  double v = 0.0, previous = 0.0;
  int hold = 0;
  for (int k = 0; k < int(seconds / ts); ++k) {
    const auto meas = encoder.sample(motor.state(), ts);
    est.update({Scalar(meas.angle_rad), Scalar(meas.velocity_rad_per_s)}, Scalar(previous), Scalar(ts));
    if (hold-- <= 0) {
      // keep the motor turning around a positive mean speed (the load acts against it)
      v = 1.5 + 1.2 * (2.0 * rng.uniform() - 1.0);
      hold = 20 + int(60 * rng.uniform());
    }
    motor.step(v, ts);
    previous = v;
  }
  return {double(est.parameters_estimate()[0]), double(est.parameters_estimate()[1]),
          double(est.parameters_estimate()[2]), m.first_order_a_per_s(), m.first_order_b_rad_per_s2_per_v(),
          load_nm / m.inertia_kgm2};
}

}  // namespace

// B̂'s bounds are the estimator's one pair (BBounds, b_min/b_max of
// [controller.estimator]): with method robust, b_max below the true B clamps
// B̂ itself, not only the law's copy; the same data without the bound find B.
TEST(RobustEstimator, ProjectsBHatToTheEstimatorsBounds) {
  const auto final_b = [](double b_max) {
    EstimatorParameters<double> p;
    p.method = EstimatorMethod::robust;
    p.b_bounds.b_max = b_max;
    Estimator<double> est(p);
    EXPECT_EQ(est.robust()->b_bounds().b_max, b_max);
    MotorParameters<double> m;
    DcMotor<double> motor(m, 10);
    EncoderSensor<double> encoder;
    GaussianNoise rng(21);
    const double ts = 1e-3;
    double v = 0.0, previous = 0.0;
    int hold = 0;
    for (int k = 0; k < 5000; ++k) {
      est.update(encoder.sample(motor.state(), ts), previous, ts);
      if (hold-- <= 0) {
        v = 1.5 + 1.2 * (2.0 * rng.uniform() - 1.0);
        hold = 20 + int(60 * rng.uniform());
      }
      motor.step(v, ts);
      previous = v;
    }
    EXPECT_LE(est.b_for_control(), b_max);
    return std::pair{est.estimate().b_hat, m.first_order_b_rad_per_s2_per_v()};
  };
  const auto [free_b, b_true] = final_b(INFINITY);
  EXPECT_NEAR(free_b, b_true, 0.05 * b_true);
  const auto [clamped_b, unused] = final_b(50.0);
  EXPECT_EQ(clamped_b, 50.0) << "B̂ itself is projected to b_max";
}

TEST(RobustEstimator, ConvergesOnEncoderDataWithoutLoad) {
  for (bool disk : {false, true}) {
    const auto r = run_open_loop<double>(0.0, 10.0, disk, 11);
    EXPECT_NEAR(r.a, r.a_true, 0.05 * r.a_true) << "disk " << disk;
    EXPECT_NEAR(r.b, r.b_true, 0.05 * r.b_true) << "disk " << disk;
    EXPECT_NEAR(r.d, 0.0, 0.02 * r.b_true) << "disk " << disk;  // d̂ small against B·1 V
  }
}

TEST(RobustEstimator, ConvergesOnEncoderDataWithLoad) {
  for (bool disk : {false, true}) {
    const auto r = run_open_loop<double>(0.004, 10.0, disk, 12);
    EXPECT_NEAR(r.a, r.a_true, 0.05 * r.a_true) << "disk " << disk;
    EXPECT_NEAR(r.b, r.b_true, 0.05 * r.b_true) << "disk " << disk;
    EXPECT_NEAR(r.d, r.d_true, 0.10 * r.d_true) << "disk " << disk;
  }
}

// The microcontroller's scalar: float and double on the same data (the plant
// runs in double, open loop, so both see the same samples) end within 0.2 %
// of each other for Â and B̂ and 0.5 % for d̂ (they differ by 1–2·10⁻⁴ here:
// float rounding, not a different algorithm), and both near the truth.
TEST(RobustEstimator, FloatAgreesWithDouble) {
  const auto f = run_open_loop<float>(0.004, 10.0, true, 13);
  const auto d = run_open_loop<double>(0.004, 10.0, true, 13);
  EXPECT_NEAR(f.a, d.a, 0.002 * d.a);
  EXPECT_NEAR(f.b, d.b, 0.002 * d.b);
  EXPECT_NEAR(f.d, d.d, 0.005 * std::abs(d.d));
  EXPECT_NEAR(d.a, d.a_true, 0.05 * d.a_true);
  EXPECT_NEAR(d.b, d.b_true, 0.05 * d.b_true);
}

TEST(RobustEstimator, RejectsNonFiniteHeldAndGlitchSamples) {
  RobustEstimator<double> est;
  est.update({0.0, 0.0}, 0.0, 1e-3);
  est.update({0.001, 1.0}, 1.0, 1e-3);
  est.update({0.002, 1.0}, 1.0, 1e-3);
  const auto before = est.counters().rejected;
  EXPECT_FALSE(est.update({std::nan(""), 1.0}, 1.0, 1e-3));
  EXPECT_FALSE(est.update({0.003, INFINITY}, 1.0, 1e-3));
  EXPECT_EQ(est.counters().rejected, before + 2);
  // after the restart, a held sample (bit-identical, ω ≠ 0) is rejected
  est.update({0.004, 1.0}, 1.0, 1e-3);
  EXPECT_FALSE(est.update({0.004, 1.0}, 1.0, 1e-3));
  EXPECT_EQ(est.counters().rejected, before + 3);
  // a glitch of 200 counts is rejected, the estimate does not move
  RobustEstimator<double> g;
  for (int k = 0; k < 10; ++k) g.update({1e-3 * k, 1.0}, 0.5, 1e-3);
  const auto theta = g.parameters_estimate();
  const auto rejected = g.counters().rejected;
  g.update({1e-3 * 10 + 200 * 6.283185307179586 / 2048, 1.0}, 0.5, 1e-3);
  EXPECT_EQ(g.counters().rejected, rejected + 1);
  EXPECT_EQ(g.parameters_estimate(), theta);
}

// The phases (RobustPhase): the first sample starts the filters; an unusable
// sample faults them, the next usable one restarts them, and they settle for
// settle_time_constants/λ_f = 0.6 s, i.e. int(0.6/Ts) + 1 samples whatever Ts
// is; a glitch settles them as well, without a restart.
TEST(RobustEstimator, PhasesOnFaultsAndGlitches) {
  for (double ts : {1e-3, 2e-3}) {
    RobustEstimator<double> est;
    EXPECT_EQ(est.phase(), RobustPhase::idle);
    double angle = 0.0;
    auto good = [&] { angle += 1.0 * ts; return est.update({angle, 1.0}, 0.5, ts); };
    EXPECT_FALSE(good());
    EXPECT_EQ(est.phase(), RobustPhase::running);
    for (int k = 0; k < 10; ++k) good();
    EXPECT_FALSE(est.update({NAN, 1.0}, 0.5, ts));
    EXPECT_EQ(est.phase(), RobustPhase::faulted);
    good();
    EXPECT_EQ(est.phase(), RobustPhase::settling);
    EXPECT_EQ(est.counters().filter_restarts, 1u);
    const auto settling = est.counters().settling;
    int n = 0;
    while (est.phase() == RobustPhase::settling && n < 100000) { good(); ++n; }
    EXPECT_EQ(n, int(0.6 / ts + 1e-9) + 1) << ts;
    EXPECT_EQ(est.counters().settling - settling, std::uint64_t(n));
    EXPECT_EQ(est.phase(), RobustPhase::running);
    for (int k = 0; k < 5; ++k) good();
    angle += 0.2;  // a glitch of 0.2 rad
    EXPECT_FALSE(est.update({angle, 1.0}, 0.5, ts));
    angle -= 0.2;
    EXPECT_EQ(est.phase(), RobustPhase::settling);
    EXPECT_EQ(est.counters().filter_restarts, 1u);
    // before the first sample, a fault has nothing to restart
    RobustEstimator<double> fresh;
    fresh.update({NAN, 0.0}, 0.0, ts);
    EXPECT_EQ(fresh.phase(), RobustPhase::idle);
    fresh.update({0.0, 0.0}, 0.0, ts);
    EXPECT_EQ(fresh.phase(), RobustPhase::running);
    EXPECT_EQ(fresh.counters().filter_restarts, 0u);
  }
}

template <typename Scalar>
void no_excitation_run(EstimatorMethod method) {
  EstimatorParameters<Scalar> p;
  p.method = method;
  Estimator<Scalar> est(p);
  GaussianNoise rng(99);
  Scalar angle = Scalar(0.3);
  Scalar max_p[2] = {0, 0};
  for (int k = 0; k < 1000000; ++k) {
    // motor at rest, encoder count flickering by one count now and then, no voltage
    const Scalar flicker = (k % 5000 == 0) ? Scalar(6.283185307179586 / 2048) : Scalar(0);
    est.update({angle + flicker, Scalar(1e-9 * rng.normal())}, Scalar(0), Scalar(1e-3));
    const auto& cov = est.covariance();
    for (int n = 0; n < 2; ++n) {
      ASSERT_TRUE(std::isfinite(cov[n])) << "k " << k;
      ASSERT_GT(cov[n], Scalar(0)) << "k " << k;
      max_p[n] = std::max(max_p[n], cov[n]);
    }
  }
  const auto bound = method == EstimatorMethod::paper ? p.rls.covariance_max : std::array<Scalar, 2>{p.robust.prior_covariance[0], p.robust.prior_covariance[1]};
  EXPECT_LE(max_p[0], bound[0] * Scalar(1.0001));
  EXPECT_LE(max_p[1], bound[1] * Scalar(1.0001));
  EXPECT_TRUE(std::isfinite(est.estimate().a_hat_per_s));
  EXPECT_TRUE(std::isfinite(est.estimate().b_hat));
}

TEST(Estimator, NoExcitationMillionStepsCovarianceBoundedPaper) { no_excitation_run<double>(EstimatorMethod::paper); }
TEST(Estimator, NoExcitationMillionStepsCovarianceBoundedRobust) { no_excitation_run<double>(EstimatorMethod::robust); }
TEST(Estimator, NoExcitationMillionStepsCovarianceBoundedRobustFloat) { no_excitation_run<float>(EstimatorMethod::robust); }

TEST(Estimator, PaperMethodIsTheLiteralRls) {
  EstimatorParameters<double> p;
  Estimator<double> est(p);
  RlsMultiForgetting<double> rls(p.rls);
  GaussianNoise rng(3);
  for (int k = 0; k < 2000; ++k) {
    const double w = 10 * rng.normal(), v = rng.normal();
    est.update({0.0, w}, v, 1e-3);
    rls.update(w, v, 1e-3);
  }
  EXPECT_EQ(est.estimate().a_hat_per_s, rls.estimate().a_hat_per_s);
  EXPECT_EQ(est.estimate().b_hat, rls.estimate().b_hat);
  EXPECT_EQ(est.load_estimate(), 0.0);
  EXPECT_EQ(est.self_tuning_load(), 0.0);
}

// A load applied while the motor holds position: with d decoupled from the
// (A, B) regression the adaptive SMC keeps the position (no runaway), while
// the literal paper estimator, which has no load term, loses it.
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

double rms_from(const dcservo::io::ControllerResult& r, double from_s) {
  const auto& t = r.trace.column("t_s");
  const auto& e = r.trace.column("true_error_deg");
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= from_s) { sum += e[k] * e[k]; ++n; }
  return std::sqrt(sum / double(n));
}

TEST(RobustEstimator, LoadStepAtRestDoesNotLoseTheMotor) {
  const auto sc = dcservo::io::load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/load-step-ideal.toml");
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    const auto& spec = sc.controllers[n];
    if (spec.name != "smc-adaptive-robust" && spec.name != "smc-adaptive-paper") continue;
    const auto r = dcservo::io::run_controller<double>(sc, n);
    const double rms = rms_from(r, 2.0);
    if (spec.name == "smc-adaptive-robust") {
      EXPECT_LT(rms, 5.0) << "robust: RMS error under load";
      const auto& d_hat = r.trace.column("d_hat_rad_per_s2");
      EXPECT_GT(d_hat.back(), 0.0) << "the load opposes positive motion: d̂ must be positive";
      EXPECT_LT(d_hat.back(), 2000.0);
    } else {
      EXPECT_GT(rms, 20.0) << "paper: no load term, the position is lost (documented)";
    }
  }
}

// The load-rejection configuration (load_feedforward, λ_d = 50 rad/s, guard
// κ_d = 4; docs/robust-estimation.md) on the ideal-sensor load scenarios: the
// adaptive SMC holds the step and the ramp within 2° RMS while the load acts,
// and the guard did hold (A, B) for part of the run.
TEST(RobustEstimator, LoadRejectionConfigurationHoldsTheLoad) {
  for (const char* name : {"load-step-ideal", "load-ramp-ideal"}) {
    const auto sc = dcservo::io::load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/" + name + ".toml");
    bool found = false;
    for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
      if (sc.controllers[n].name != "smc-adaptive-robust-ff") continue;
      found = true;
      EXPECT_TRUE(sc.controllers[n].smc()->estimator.load_feedforward);
      const auto r = dcservo::io::run_controller<double>(sc, n);
      EXPECT_LT(rms_from(r, 2.0), 2.0) << name;
      const auto& d_hat = r.trace.column("d_hat_rad_per_s2");
      EXPECT_GT(d_hat.back(), 0.0) << name;
    }
    EXPECT_TRUE(found) << name;
  }
}

TEST(RobustEstimator, LoadStepGuardHoldsAAndBWhileTheLoadMoves) {
  RobustEstimatorParameters<double> p;
  p.load_step_threshold = 4.0;
  p.load_filter_bandwidth_rad_per_s = 50.0;
  MotorParameters<double> m;
  DcMotor<double> motor(m, 10);
  RobustEstimator<double> guarded(p), plain;
  GaussianNoise rng(5);
  const double ts = 1e-3;
  double v = 0.0, previous = 0.0;
  int hold = 0;
  double guarded_departure = 0.0, plain_departure = 0.0, load_sum = 0.0;  // over the load's first 1–2 s
  const double a = m.first_order_a_per_s(), b = m.first_order_b_rad_per_s2_per_v();
  for (int k = 0; k < 6000; ++k) {
    if (k == 3000) {
      m.load_torque_nm = 0.002;
      motor.set_parameters(m);
    }
    const Measurement<double> meas{motor.state().angle_rad, motor.state().velocity_rad_per_s};
    guarded.update(meas, previous, ts);
    plain.update(meas, previous, ts);
    if (k >= 3000 && k < 4000) {
      auto departure = [&](const RobustEstimator<double>& e) {
        return std::max(std::abs(e.estimate().a_hat_per_s / a - 1.0), std::abs(e.estimate().b_hat / b - 1.0));
      };
      guarded_departure = std::max(guarded_departure, departure(guarded));
      plain_departure = std::max(plain_departure, departure(plain));
    }
    if (k >= 3500 && k < 5000) load_sum += guarded.load_estimate();
    if (hold-- <= 0) {
      v = 1.5 + 1.2 * (2.0 * rng.uniform() - 1.0);
      hold = 20 + int(60 * rng.uniform());
    }
    motor.step(v, ts);
    previous = v;
  }
  EXPECT_GT(guarded.counters().load_guarded, 0u);
  EXPECT_EQ(plain.counters().load_guarded, 0u);
  // while the load's transient passes the high-pass (its first second), the guard
  // holds (A, B) where they were; the unguarded estimator reads it as a change of B
  EXPECT_LT(guarded_departure, 0.01);
  EXPECT_GT(plain_departure, 0.10);
  const double load = 0.002 / m.inertia_kgm2;
  EXPECT_NEAR(load_sum / 1500.0, load, 0.02 * load);
  // 3 s after the step (the guard has let go and (A, B) learn again) still inside ±5 %
  EXPECT_NEAR(guarded.estimate().a_hat_per_s, a, 0.05 * a);
  EXPECT_NEAR(guarded.estimate().b_hat, b, 0.05 * b);
}

}  // namespace

namespace {

/// Open loop, ideal angle and velocity, a voltage that moves the motor like the
/// paper's sine (k_m ω_d + ω̇_d/B with ω_d = 0.5π·π cos πt); the disk is added
/// (or removed) at 5 s. Returns the last time in [5, 10) s at which Â or B̂
/// was outside a band of ±15 % (5.0 if never), and the estimator's counters.
struct ChangeRun {
  double last_out_s;
  RobustEstimatorCounters counters;
  std::uint64_t rising = 0;  // samples in RobustPhase::rising
};
ChangeRun inertia_change_run(bool add_disk, bool restart) {
  MotorParameters<double> m;
  if (!add_disk) m.inertia_kgm2 += QubeServo2::disk_inertia_kgm2;
  DcMotor<double> motor(m, 10);
  RobustEstimatorParameters<double> p;
  p.restart_filters_on_change = restart;
  RobustEstimator<double> est(p);
  const double ts = 1e-3, pi = 3.14159265358979323846;
  double previous = 0.0, last_out = 5.0;
  std::uint64_t rising = 0;
  for (int k = 0; k < 10000; ++k) {
    if (k == 5000) {
      m.inertia_kgm2 += (add_disk ? 1.0 : -1.0) * QubeServo2::disk_inertia_kgm2;
      motor.set_parameters(m);
    }
    const double t = k * ts;
    est.update({motor.state().angle_rad, motor.state().velocity_rad_per_s}, previous, ts);
    if (est.phase() == RobustPhase::rising) ++rising;
    const double a = m.first_order_a_per_s(), b = m.first_order_b_rad_per_s2_per_v();
    if (k >= 5000 && (std::abs(est.estimate().a_hat_per_s / a - 1.0) > 0.15 || std::abs(est.estimate().b_hat / b - 1.0) > 0.15))
      last_out = t;
    const double w = 0.5 * pi * pi * std::cos(pi * t), w_dot = -0.5 * pi * pi * pi * std::sin(pi * t);
    const double v = a / b * w + w_dot / b;
    motor.step(v, ts);
    previous = v;
  }
  return {last_out, est.counters(), rising};
}

}  // namespace

// restart_filters_on_change: after the detector fires the λ_f filters start
// again from that sample, with ω₀ ċ_f taking out their free response, so the
// regression sees the new plant only. Adding or removing the disk mid-run, the
// estimates are back inside ±15 % for good within 1 s; without the restart the
// filters' memory of the old plant keeps them out for longer.
TEST(RobustEstimator, RestartOnChangeRelearnsAnInertiaChangeWithinOneSecond) {
  for (bool add : {true, false}) {
    const auto with = inertia_change_run(add, true);
    EXPECT_LT(with.last_out_s, 6.0) << (add ? "disk added" : "disk removed");
    EXPECT_GE(with.counters.change_restarts, 1u);
    // after each restart no update until c_f = 1 − e^(−λt)(1 + λt) ≥ 0.5 (λt = 1.678, the
    // 168th sample at λ = 10 rad/s): rising at the restart's own sample and the 167 after it
    EXPECT_EQ(with.rising, 168u * with.counters.change_restarts);
    const auto without = inertia_change_run(add, false);
    EXPECT_EQ(without.counters.change_restarts, 0u);
    EXPECT_GT(without.last_out_s, with.last_out_s + 0.3) << (add ? "disk added" : "disk removed");
  }
}

// A load step is not an inertia change: in the closed-loop load scenarios the
// detector fires at the onset, d̂ has left d̄ by far more than load_step_ratio
// of the model's other terms, and the filters are not restarted.
// With the restart alone the rows equal those without it, bit for bit. With
// the load-rejection keys too, the guard holds (A, B) during the load's
// transient and runs the detector on the held samples, so the detector's state
// (and with it the time of later information resets) differs: there the check
// is that no restart happened and the load is still held within 2°.
TEST(RobustEstimator, RestartOnChangeLeavesALoadStepToTheLoadEstimate) {
  for (const char* name : {"load-step-ideal", "load-step-encoder", "load-ramp-ideal", "load-ramp-encoder"}) {
    auto sc = dcservo::io::load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/" + name + ".toml");
    int found = 0;
    for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
      if (sc.controllers[n].name != "smc-adaptive-robust-restart" &&
          sc.controllers[n].name != "smc-adaptive-robust-ff-restart")
        continue;
      ++found;
      ASSERT_TRUE(sc.controllers[n].smc()->estimator.robust.restart_filters_on_change);
      const auto with = dcservo::io::run_controller<double>(sc, n);
      ASSERT_TRUE(with.robust_estimator_counters.has_value());
      EXPECT_EQ(with.robust_estimator_counters->change_restarts, 0u) << name << " " << sc.controllers[n].name;
      EXPECT_GE(with.robust_estimator_counters->load_steps, 1u) << name << " " << sc.controllers[n].name;
      if (sc.controllers[n].smc()->estimator.load_feedforward) {
        EXPECT_GE(with.robust_estimator_counters->load_guarded, 1u) << name;
        EXPECT_LT(rms_from(with, 2.0), 2.0) << name;
      } else {
        sc.controllers[n].smc()->estimator.robust.restart_filters_on_change = false;
        const auto without = dcservo::io::run_controller<double>(sc, n);
        EXPECT_EQ(with.trace.column("a_hat_per_s"), without.trace.column("a_hat_per_s")) << name;
        EXPECT_EQ(with.trace.column("b_hat"), without.trace.column("b_hat")) << name;
      }
    }
    EXPECT_EQ(found, 2) << name;
  }
}

namespace {
/// Seconds after change_s until Â and B̂ are inside ±15 % for good (the trace's end − change_s if never).
double reentry_s(const dcservo::io::ControllerResult& r, double change_s) {
  const auto &t = r.trace.column("t_s"), &a = r.trace.column("a_hat_per_s"), &at = r.trace.column("a_true_per_s");
  const auto &b = r.trace.column("b_hat"), &bt = r.trace.column("b_true");
  double last_out = change_s;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= change_s && (std::abs(a[k] / at[k] - 1.0) > 0.15 || std::abs(b[k] / bt[k] - 1.0) > 0.15))
      last_out = t[k] + (t[1] - t[0]);
  return last_out - change_s;
}
}  // namespace

// The restart with the load-rejection keys, closed loop on the sine cases with
// the encoder: the disk added or removed early and late in the run, both SMC
// types back inside ±15 % within 1 s. Without the restart the same rows take
// longer; in float as well within 1 s. (Late in case 2-1 this needs the
// classifier to use the λ_f d̂, which has not yet absorbed the model error,
// and the holdoff to count the samples the detector sees, not the updates.)
TEST(RobustEstimator, RestartWithTheLoadRejectionRelearnsAnInertiaChangeWithinOneSecond) {
  for (const char* name : {"case-2-1-encoder-added", "case-2-2-encoder-removed"}) {
    auto sc = dcservo::io::load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/" + name + ".toml");
    sc.integrator = dcservo::Integrator::rk4;  // the integrator docs/robust-estimation.md measured with
    ASSERT_EQ(sc.schedule.size(), 1u) << name;
    int found = 0;
    for (double change_s : {4.0, 7.7}) {
      sc.schedule[0].at_s = change_s;
      for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
        if (sc.controllers[n].name.find("-robust-ff-restart") == std::string::npos) continue;
        ++found;
        auto& robust = sc.controllers[n].smc()->estimator.robust;
        ASSERT_TRUE(robust.restart_filters_on_change);
        const auto run = dcservo::io::run_controller<double>(sc, n);
        ASSERT_TRUE(run.robust_estimator_counters.has_value());
        EXPECT_GE(run.robust_estimator_counters->change_restarts, 1u) << name << " at " << change_s;
        const double with = reentry_s(run, change_s);
        EXPECT_LT(with, 1.0) << name << " " << sc.controllers[n].name << " at " << change_s;
        // the microcontroller's scalar: the same within 1 s
        EXPECT_LT(reentry_s(dcservo::io::run_controller<float>(sc, n), change_s), 1.0)
            << name << " " << sc.controllers[n].name << " at " << change_s << " (float)";
        robust.restart_filters_on_change = false;
        const double without = reentry_s(dcservo::io::run_controller<double>(sc, n), change_s);
        robust.restart_filters_on_change = true;
        EXPECT_GT(without, with + 0.3) << name << " " << sc.controllers[n].name << " at " << change_s;
      }
    }
    EXPECT_EQ(found, 4) << name;
  }
}

// Why no estimator can re-enter the band on the ramp cases: with b = τ_c = 0,
// A/B = k_m for every J, so at a constant voltage the motor with and without
// the disk settles to the same speed v/k_m; once the transients have died out
// the encoder sees the same counts per sample from both.
TEST(RobustEstimator, ConstantSpeedDataDoNotTellTheDisk) {
  MotorParameters<double> bare, disk;
  disk.inertia_kgm2 += QubeServo2::disk_inertia_kgm2;
  DcMotor<double> a(bare, 10), b(disk, 10);
  EncoderSensor<double> ea, eb;
  const double ts = 1e-3, v = 0.066;  // ≈ k_m·π/2 rad/s: the paper ramp's speed
  const double count = 2.0 * 3.14159265358979323846 / 2048.0;
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 3000; ++k) {
    const double qa = ea.sample(a.state(), ts).angle_rad, qb = eb.sample(b.state(), ts).angle_rad;
    if (k >= 2000) {  // the last second: θ_a − θ_b is a constant (the transient's), up to one count
      lo = std::min(lo, qa - qb);
      hi = std::max(hi, qa - qb);
    }
    a.step(v, ts);
    b.step(v, ts);
  }
  EXPECT_NEAR(a.state().velocity_rad_per_s, b.state().velocity_rad_per_s, 1e-9);
  EXPECT_LE(hi - lo, count * 1.001);
  EXPECT_GT(bare.first_order_b_rad_per_s2_per_v(), 4.0 * disk.first_order_b_rad_per_s2_per_v());
}

// The load-step guard is paused for change_holdoff_s after the start,
// counted in samples that carry information: d̂, computed with the prior's Â
// and B̂, moves with the motion and would hold back the first informative
// samples. On the encoder ramp of case 1-1 (where they are nearly all the
// information there is) the load-rejection rows meet the 15 % target whether
// the ramp starts at once or after the motor has rested for 1 s. (Without the
// pause 18.9 %; with a pause counted in all samples, 46–65 % after a rest:
// docs/robust-estimation.md.)
TEST(RobustEstimator, LoadStepGuardLetsTheFirstMotionTeach) {
  const std::string folder = std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/";
  for (const char* start : {"0.0", "1.0"}) {
    const std::string toml = std::string("extends = \"case-1-1-encoder.toml\"\n[reference]\nstart_s = ") + start + "\n";
    const auto sc = dcservo::io::load_scenario_string(toml, folder + "start-" + start + ".toml");
    ASSERT_EQ(sc.reference.component(0).start_s, std::stod(start));
    int found = 0;
    for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
      if (sc.controllers[n].smc()->estimator.robust.load_step_threshold <= 0.0) continue;
      ++found;
      const auto r = dcservo::io::run_controller<double>(sc, n);
      EXPECT_LE(r.figures.estimate_error_a_pct, 15.0) << sc.controllers[n].name << " start " << start;
      EXPECT_LE(r.figures.estimate_error_b_pct, 15.0) << sc.controllers[n].name << " start " << start;
    }
    EXPECT_EQ(found, 4);
  }
}

// A guard that holds longer than 10/λ_h is not watching a load step's transient
// (it has decayed to e⁻¹⁰ by then): it lets go. Open loop, the disk added at 2 s
// with the guard on and no restart: d̂, computed with the old Â and B̂, moves
// with the motion, and without the limit the guard would hold (A, B) to the end.
TEST(RobustEstimator, LoadStepGuardLetsGoAfterTenHighPassTimeConstants) {
  RobustEstimatorParameters<double> p;
  p.load_step_threshold = 4.0;
  p.load_filter_bandwidth_rad_per_s = 50.0;
  MotorParameters<double> m;
  DcMotor<double> motor(m, 10);
  RobustEstimator<double> est(p);
  const double ts = 1e-3, pi = 3.14159265358979323846;
  double previous = 0.0;
  std::uint64_t updates_at_change = 0, guarded_at_change = 0;
  for (int k = 0; k < 12000; ++k) {
    if (k == 2000) {
      m.inertia_kgm2 += QubeServo2::disk_inertia_kgm2;
      motor.set_parameters(m);
      updates_at_change = est.counters().updates;
      guarded_at_change = est.counters().load_guarded;
    }
    est.update({motor.state().angle_rad, motor.state().velocity_rad_per_s}, previous, ts);
    const double t = k * ts, a = m.first_order_a_per_s(), b = m.first_order_b_rad_per_s2_per_v();
    const double w = 0.5 * pi * pi * std::cos(pi * t), w_dot = -0.5 * pi * pi * pi * std::sin(pi * t);
    const double v = a / b * w + w_dot / b;
    motor.step(v, ts);
    previous = v;
  }
  const double five_s = 10.0 / p.load_highpass_rad_per_s / ts;
  EXPECT_GT(est.counters().load_guarded - guarded_at_change, 0.5 * five_s);  // the guard did hold after the change
  EXPECT_GT(est.counters().updates - updates_at_change, 2000u);               // and let go
  const double a = m.first_order_a_per_s(), b = m.first_order_b_rad_per_s2_per_v();
  EXPECT_NEAR(est.estimate().a_hat_per_s, a, 0.15 * a);
  EXPECT_NEAR(est.estimate().b_hat, b, 0.15 * b);
}

