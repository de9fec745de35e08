// bench/paper_cases.hpp — the sixteen paper runs (Table 5 cases × four
// controllers, docs/model.md §3 defaults, ideal sensor) built from the numeric
// core directly, and a lean loop of docs/model.md §4 for either integrator.
//
// `run_closed_loop` uses dcservo::ClosedLoop (the library's loop, with its
// SampleRecord and MetricsAccumulator); `run_lean` is the same five steps
// with only the figures the side-by-side comparison needs (RMS and max
// error, Eq. 40 energy, electrical energy), to show the cost of the loop
// machinery itself. Both give identical numbers for the same integrator.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "dcservo/closed_loop.hpp"
#include "dcservo/continuous_riccati.hpp"

namespace dcservo::bench {

struct PaperCase {
  const char* id;
  Attachment attachment;
  bool sine;
};
inline constexpr std::array<PaperCase, 4> kPaperCases{{{"case-1-1", Attachment::none, false},
                                                       {"case-1-2", Attachment::disk, false},
                                                       {"case-2-1", Attachment::none, true},
                                                       {"case-2-2", Attachment::disk, true}}};
inline constexpr std::array<const char*, 4> kControllerNames{"smc-fixed", "smc-adaptive", "lqr", "pid"};

template <typename Scalar>
LoopSettings<Scalar> paper_settings(const PaperCase& c, double duration_s = 10.0) {
  LoopSettings<Scalar> s;
  s.duration_s = duration_s;
  s.sample_time_s = 1e-3;
  s.substeps = 10;
  s.motor = qube_servo_2<Scalar>(c.attachment);
  return s;
}

template <typename Scalar>
Reference<Scalar> paper_reference(const PaperCase& c) {
  return c.sine ? paper_sine<Scalar>() : paper_ramp<Scalar>();
}

template <typename Scalar>
SlidingModeController<Scalar> paper_smc(bool adaptive) {
  SlidingModeParameters<Scalar> p;
  p.mode = adaptive ? SwitchingGainMode::adaptive : SwitchingGainMode::fixed;
  return SlidingModeController<Scalar>(p);
}

template <typename Scalar>
LqrController<Scalar> paper_lqr() {
  const double jn = qube_servo_2_inertia_kgm2(Attachment::none);
  const double an = QubeServo2::torque_constant_nm_per_a * QubeServo2::backemf_constant_v_s_per_rad /
                    (jn * QubeServo2::resistance_ohm);
  const double bn = QubeServo2::torque_constant_nm_per_a / (jn * QubeServo2::resistance_ohm);
  const auto sol = paper_error_model_lqr(an, bn, 1000.0, 1.0, 1.0);
  LqrParameters<Scalar> p;
  p.gain = {Scalar(sol.k(0, 0)), Scalar(sol.k(0, 1))};
  p.nominal_a_per_s = Scalar(an);
  p.nominal_b = Scalar(bn);
  return LqrController<Scalar>(p);
}

/// Controller `index` of kControllerNames.
template <typename Scalar>
AnyController<Scalar> paper_controller(int index) {
  switch (index) {
    case 0: return paper_smc<Scalar>(false);
    case 1: return paper_smc<Scalar>(true);
    case 2: return paper_lqr<Scalar>();
    default: return PidController<Scalar>(PidParameters<Scalar>{});
  }
}

/// True when this build's LoopSettings can select the integrator.
template <typename Scalar>
inline constexpr bool kClosedLoopHasIntegrator = requires(LoopSettings<Scalar> s) { s.integrator; };

/// One run through dcservo::ClosedLoop. Returns false (and leaves `out`
/// alone) if the requested integrator cannot be selected in ClosedLoop.
template <typename Scalar>
bool run_closed_loop(const PaperCase& c, int controller, Integrator integrator, double duration_s,
                     Figures& out) {
  LoopSettings<Scalar> s = paper_settings<Scalar>(c, duration_s);
  if constexpr (kClosedLoopHasIntegrator<Scalar>) {
    s.integrator = integrator;
  } else if (integrator != Integrator::rk4) {
    return false;
  }
  ClosedLoop<Scalar> loop(s, IdealSensor<Scalar>(), paper_reference<Scalar>(c), paper_controller<Scalar>(controller));
  out = loop.run();
  return true;
}

struct LeanFigures {
  double rms_error_deg = 0, max_abs_error_deg = 0, energy_paper_j = 0, energy_electrical_j = 0;
};

/// docs/model.md §4 with the ideal sensor and no schedule, minimal bookkeeping.
template <typename Scalar, typename Controller>
LeanFigures run_lean(const LoopSettings<Scalar>& s, const Reference<Scalar>& reference, Controller controller,
                     Integrator integrator) noexcept {
  DcMotor<Scalar> motor(s.motor, s.substeps, integrator);
  motor.reset(s.initial_state);
  motor.prepare(double(Scalar(s.sample_time_s)));
  controller.reset();
  const std::uint64_t n = s.sample_count();
  const Scalar ts = Scalar(s.sample_time_s);
  const double km = s.nominal_backemf_v_s_per_rad, r = s.nominal_resistance_ohm;
  Scalar previous_voltage = Scalar(0);
  double sum_sq = 0, max_abs = 0, energy_paper = 0;
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = double(k) * s.sample_time_s;
    const MotorState<Scalar> truth = motor.state();
    const Measurement<Scalar> measured{truth.angle_rad, truth.velocity_rad_per_s};
    const ReferenceSample<Scalar> ref = reference.evaluate(Scalar(t));
    const Scalar command = controller.update({measured, ref, previous_voltage, ts});
    const Scalar v = limit_voltage(command, s.motor.voltage_limit_v).voltage_v;
    const double err = double(ref.angle_rad) - double(truth.angle_rad);
    sum_sq += err * err;
    max_abs = std::max(max_abs, std::abs(err));
    energy_paper += double(v) * (double(v) - km * double(measured.velocity_rad_per_s)) / r * s.sample_time_s;
    motor.step(v, ts);
    previous_voltage = v;
  }
  LeanFigures f;
  f.rms_error_deg = std::sqrt(sum_sq / double(n > 0 ? n : 1)) * MetricsAccumulator::kDegPerRad;
  f.max_abs_error_deg = max_abs * MetricsAccumulator::kDegPerRad;
  f.energy_paper_j = energy_paper;
  f.energy_electrical_j = double(motor.energy().electrical_j);
  return f;
}

/// run_lean for paper controller `index`, dispatched to the concrete type.
template <typename Scalar>
LeanFigures run_lean_paper(const PaperCase& c, int controller, Integrator integrator, double duration_s) {
  const auto s = paper_settings<Scalar>(c, duration_s);
  const auto ref = paper_reference<Scalar>(c);
  switch (controller) {
    case 0: return run_lean(s, ref, paper_smc<Scalar>(false), integrator);
    case 1: return run_lean(s, ref, paper_smc<Scalar>(true), integrator);
    case 2: return run_lean(s, ref, paper_lqr<Scalar>(), integrator);
    default: return run_lean(s, ref, PidController<Scalar>(PidParameters<Scalar>{}), integrator);
  }
}

}  // namespace dcservo::bench
