// bench/paper_cases.hpp — the sixteen paper runs (Table 5 cases × four
// controllers, ideal sensor) as scenarios/paper/*.toml define them (compiled
// in, io::paper_scenarios(), read by the loader), and a lean loop of
// docs/model.md §4 for either integrator.
//
// `run_closed_loop` uses dcservo::ClosedLoop (the library's loop, with its
// SampleRecord and MetricsAccumulator); `run_lean` is the same five steps
// with only the figures the side-by-side comparison needs (RMS and max
// error, Eq. 40 energy, electrical energy), to show the cost of the loop
// machinery itself. Both give identical numbers for the same integrator.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::bench {

struct PaperCase {
  std::string id;         // "case-1-1"
  io::Scenario scenario;  // as its file defines it
};
/// Every paper case, loaded once.
inline const std::vector<PaperCase>& paper_cases() {
  static const std::vector<PaperCase> cases = [] {
    std::vector<PaperCase> out;
    for (const auto& e : io::paper_scenarios()) out.push_back({e.id, io::load_scenario_string(e.text, e.path)});
    return out;
  }();
  return cases;
}
/// The case the per-step and closed-loop benchmarks use: sine reference with the disk (case 2-2).
inline const PaperCase& busiest_case() {
  for (const auto& c : paper_cases())
    if (c.scenario.reference_type == ReferenceKind::sine && c.scenario.attachment == Attachment::disk) return c;
  return paper_cases().back();
}

/// The case's loop in `Scalar` with the given integrator and duration.
template <typename Scalar>
LoopSettings<Scalar> paper_settings(const PaperCase& c, Integrator integrator, double duration_s) {
  LoopSettings<Scalar> s = convert_loop_settings<Scalar>(c.scenario.loop_settings());
  s.duration_s = duration_s;
  s.integrator = integrator;
  return s;
}

template <typename Scalar>
Reference<Scalar> paper_reference(const PaperCase& c) {
  return io::convert_reference<Scalar>(c.scenario.reference);
}

/// Controller `index` of the case, as the library builds it.
template <typename Scalar>
AnyController<Scalar> paper_controller(const PaperCase& c, std::size_t index) {
  return io::make_controller<Scalar>(c.scenario.controllers.at(index));
}
/// The case's first controller of the given type, as its concrete class.
template <typename Controller, typename Scalar>
Controller paper_controller_of(const PaperCase& c, io::ControllerType type) {
  for (const auto& spec : c.scenario.controllers)
    if (spec.type() == type) return std::get<Controller>(io::make_controller<Scalar>(spec).variant());
  throw std::logic_error("no such controller in " + c.id);
}

/// One run through dcservo::ClosedLoop; with `reference_table` (tabulate of
/// the case's reference) step 3 reads it instead of evaluating the reference.
template <typename Scalar>
Figures run_closed_loop(const PaperCase& c, std::size_t controller, Integrator integrator, double duration_s,
                        std::span<const ReferenceSample<Scalar>> reference_table = {}) {
  ClosedLoop<Scalar> loop(paper_settings<Scalar>(c, integrator, duration_s), IdealSensor<Scalar>(),
                          paper_reference<Scalar>(c), paper_controller<Scalar>(c, controller));
  loop.use_reference_table(reference_table);
  return loop.run();
}

/// Every controller of the case through dcservo::ClosedLoop, the reference
/// tabulated once and shared, as io::run_scenario does.
template <typename Scalar>
std::vector<Figures> run_case_closed_loop(const PaperCase& c, Integrator integrator, double duration_s) {
  const LoopSettings<Scalar> settings = paper_settings<Scalar>(c, integrator, duration_s);
  std::vector<ReferenceSample<Scalar>> table(settings.sample_count());
  tabulate(paper_reference<Scalar>(c), settings.sample_time_s, std::span<ReferenceSample<Scalar>>(table));
  std::vector<Figures> out;
  for (std::size_t k = 0; k < c.scenario.controllers.size(); ++k)
    out.push_back(run_closed_loop<Scalar>(c, k, integrator, duration_s, table));
  return out;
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

/// run_lean for controller `index` of the case, dispatched to the concrete type.
template <typename Scalar>
LeanFigures run_lean_paper(const PaperCase& c, std::size_t controller, Integrator integrator, double duration_s) {
  const auto s = paper_settings<Scalar>(c, integrator, duration_s);
  const auto ref = paper_reference<Scalar>(c);
  return std::visit([&](const auto& law) { return run_lean(s, ref, law, integrator); },
                    paper_controller<Scalar>(c, controller).variant());
}

}  // namespace dcservo::bench
