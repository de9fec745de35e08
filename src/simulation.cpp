#include "dcservo/io/simulation.hpp"

#include <stdexcept>
#include <variant>

#include "dcservo/divergence.hpp"

namespace dcservo::io {

const std::vector<double>& Trace::column(std::string_view name) const {
  for (std::size_t n = 0; n < kSignalNames.size(); ++n)
    if (kSignalNames[n] == name) return columns[n];
  throw std::out_of_range("no signal named " + std::string(name));
}

namespace {

template <typename To, typename From>
MotorParameters<To> cast(const MotorParameters<From>& p) {
  MotorParameters<To> q;
  q.resistance_ohm = To(p.resistance_ohm);
  q.inductance_h = To(p.inductance_h);
  q.torque_constant_nm_per_a = To(p.torque_constant_nm_per_a);
  q.backemf_constant_v_s_per_rad = To(p.backemf_constant_v_s_per_rad);
  q.inertia_kgm2 = To(p.inertia_kgm2);
  q.viscous_friction_nm_s_per_rad = To(p.viscous_friction_nm_s_per_rad);
  q.coulomb_friction_nm = To(p.coulomb_friction_nm);
  q.coulomb_smoothing_rad_per_s = To(p.coulomb_smoothing_rad_per_s);
  q.load_torque_nm = To(p.load_torque_nm);
  q.voltage_limit_v = To(p.voltage_limit_v);
  return q;
}

template <typename To>
Reference<To> cast(const Reference<double>& r) {
  Reference<To> out;
  out.set_offset_rad(To(r.offset_rad()));
  for (int n = 0; n < r.size(); ++n) {
    const auto& c = r.component(n);
    ReferenceComponent<To> d;
    d.kind = c.kind;
    d.start_s = To(c.start_s);
    d.slope_rad_per_s = To(c.slope_rad_per_s);
    d.amplitude_rad = To(c.amplitude_rad);
    d.frequency_hz = To(c.frequency_hz);
    d.phase_rad = To(c.phase_rad);
    d.rise_time_s = To(c.rise_time_s);
    out.add(d);
  }
  return out;
}

template <typename To>
std::array<To, 2> cast(const std::array<double, 2>& a) {
  return {To(a[0]), To(a[1])};
}

}  // namespace

template <typename Scalar>
AnyController<Scalar> make_controller(const ControllerSpec& spec) {
  switch (spec.type) {
    case ControllerType::pid: {
      PidParameters<Scalar> p;
      p.kp = Scalar(spec.pid.kp);
      p.ki = Scalar(spec.pid.ki);
      p.kd = Scalar(spec.pid.kd);
      p.anti_windup = spec.pid.anti_windup;
      p.voltage_limit_v = Scalar(spec.pid.voltage_limit_v);
      return PidController<Scalar>(p);
    }
    case ControllerType::lqr: {
      LqrParameters<Scalar> p;
      p.gain = cast<Scalar>(spec.lqr.gain);
      p.nominal_a_per_s = Scalar(spec.lqr.nominal_a_per_s);
      p.nominal_b = Scalar(spec.lqr.nominal_b);
      return LqrController<Scalar>(p);
    }
    case ControllerType::smc_fixed:
    case ControllerType::smc_adaptive: {
      const auto& s = spec.smc;
      SlidingModeParameters<Scalar> p;
      p.mode = s.mode;
      p.c = Scalar(s.c);
      p.rho = Scalar(s.rho);
      p.self_tuning = {Scalar(s.self_tuning.increase_ratio), Scalar(s.self_tuning.reduction),
                       Scalar(s.self_tuning.rho_min)};
      p.estimator.method = s.estimator.method;
      p.estimator.rls.forgetting = cast<Scalar>(s.estimator.rls.forgetting);
      p.estimator.rls.initial_estimate = cast<Scalar>(s.estimator.rls.initial_estimate);
      p.estimator.rls.initial_covariance = cast<Scalar>(s.estimator.rls.initial_covariance);
      p.estimator.rls.covariance_max = cast<Scalar>(s.estimator.rls.covariance_max);
      p.estimator.b_min = Scalar(s.estimator.b_min);
      p.estimator.b_max = Scalar(s.estimator.b_max);
      p.estimator.load_in_self_tuning = s.estimator.load_in_self_tuning;
      p.estimator.load_feedforward = s.estimator.load_feedforward;
      const auto& r = s.estimator.robust;
      auto& q = p.estimator.robust;
      q.filter_bandwidth_rad_per_s = Scalar(r.filter_bandwidth_rad_per_s);
      q.forgetting = Scalar(r.forgetting);
      for (int n = 0; n < 3; ++n) {
        q.initial_estimate[n] = Scalar(r.initial_estimate[n]);
        q.initial_covariance[n] = Scalar(r.initial_covariance[n]);
      }
      q.information_trace_max = Scalar(r.information_trace_max);
      q.a_min = Scalar(r.a_min);
      q.a_max = Scalar(r.a_max);
      q.b_min = Scalar(r.b_min);
      q.b_max = Scalar(r.b_max);
      q.d_max = Scalar(r.d_max);
      q.voltage_gate_v = Scalar(r.voltage_gate_v);
      q.velocity_gate_rad_per_s = Scalar(r.velocity_gate_rad_per_s);
      q.outlier_threshold = Scalar(r.outlier_threshold);
      q.load_highpass_rad_per_s = Scalar(r.load_highpass_rad_per_s);
      q.load_filter_bandwidth_rad_per_s = Scalar(r.load_filter_bandwidth_rad_per_s);
      q.load_step_threshold = Scalar(r.load_step_threshold);
      q.restart_filters_on_change = r.restart_filters_on_change;
      q.load_step_ratio = Scalar(r.load_step_ratio);
      q.glitch_threshold_rad = Scalar(r.glitch_threshold_rad);
      q.max_glitch_run_s = Scalar(r.max_glitch_run_s);
      q.settle_time_constants = Scalar(r.settle_time_constants);
      q.change_threshold = Scalar(r.change_threshold);
      q.change_memory_s = Scalar(r.change_memory_s);
      q.change_holdoff_s = Scalar(r.change_holdoff_s);
      q.restart_settle_level = Scalar(r.restart_settle_level);
      return SlidingModeController<Scalar>(p);
    }
  }
  return PidController<Scalar>();
}

template <typename Scalar>
AnySensor<Scalar> make_sensor(const SensorSpec& spec) {
  if (spec.model == SensorModel::ideal) return IdealSensor<Scalar>();
  EncoderParameters<Scalar> p;
  p.counts_per_rev = spec.encoder.counts_per_rev;
  p.cutoff_rad_per_s = Scalar(spec.encoder.cutoff_rad_per_s);
  p.noise_std_rad = Scalar(spec.encoder.noise_std_rad);
  p.noise_seed = spec.encoder.noise_seed;
  return EncoderSensor<Scalar>(p);
}

template <typename Scalar>
ControllerResult run_controller(const Scenario& sc, std::size_t index, bool record, const RunPoll& poll) {
  const ControllerSpec& spec = sc.controllers.at(index);
  LoopSettings<Scalar> settings;
  settings.duration_s = sc.duration_s;
  settings.sample_time_s = sc.sample_time_s;
  settings.substeps = sc.substeps;
  settings.integrator = sc.integrator;
  settings.motor = cast<Scalar>(sc.motor);
  settings.jitter_max_s = sc.sensor.jitter_max_s;
  settings.jitter_seed = sc.sensor.jitter_seed;
  std::vector<PlantChange<Scalar>> schedule;
  for (const auto& ev : sc.schedule) schedule.push_back({ev.at_s, cast<Scalar>(ev.parameters)});
  ClosedLoop<Scalar> loop(settings, make_sensor<Scalar>(sc.sensor), cast<Scalar>(sc.reference),
                          make_controller<Scalar>(spec), schedule, sc.sensor.faults);
  ControllerResult result;
  result.spec = spec;
  if (record)
    for (auto& c : result.trace.columns) c.reserve(settings.sample_count());
  while (!loop.done()) {
    if (poll && loop.sample_index() % kPollSamples == 0) poll();
    const SampleRecord<Scalar> r = loop.step();
    if (record) {
      const auto values = signal_values(r);
      for (std::size_t j = 0; j < values.size(); ++j) result.trace.columns[j].push_back(values[j]);
    }
    const Divergence d = divergence(r, loop.motor().state());
    if (d != Divergence::none && !result.diverged_at_s) result.diverged_at_s = double(r.time_s);
    if (d == Divergence::non_finite) break;
  }
  result.figures = loop.figures();
  if (const auto* smc = std::get_if<SlidingModeController<Scalar>>(&loop.controller().variant()))
    if (spec.smc.estimator.method == EstimatorMethod::robust)
      result.robust_estimator_counters = smc->estimator().robust().counters();
  return result;
}

template AnyController<double> make_controller<double>(const ControllerSpec&);
template AnyController<float> make_controller<float>(const ControllerSpec&);
template AnySensor<double> make_sensor<double>(const SensorSpec&);
template AnySensor<float> make_sensor<float>(const SensorSpec&);
template ControllerResult run_controller<double>(const Scenario&, std::size_t, bool, const RunPoll&);
template ControllerResult run_controller<float>(const Scenario&, std::size_t, bool, const RunPoll&);

ScenarioResult run_scenario(const Scenario& scenario, bool record, const RunPoll& poll) {
  ScenarioResult out;
  out.scenario = scenario;
  for (std::size_t n = 0; n < scenario.controllers.size(); ++n)
    out.controllers.push_back(run_controller<double>(scenario, n, record, poll));
  return out;
}

}  // namespace dcservo::io
