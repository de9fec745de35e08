// Runs a loaded scenario: the spec's double parameters become the core's
// Scalar ones through the one conversion of parameter_fields.hpp.
#include "dcservo/run/simulation.hpp"

#include <stdexcept>
#include <type_traits>
#include <variant>

#include "dcservo/divergence.hpp"
#include "dcservo/inline.hpp"

namespace dcservo::io {

const std::vector<double>& Trace::column(std::string_view name) const {
  for (std::size_t n = 0; n < kSignalNames.size(); ++n)
    if (kSignalNames[n] == name) return columns[n];
  throw std::out_of_range("no signal named " + std::string(name));
}

template <typename To>
Reference<To> convert_reference(const Reference<double>& r) {
  Reference<To> out;
  out.set_offset_rad(To(r.offset_rad()));
  for (int n = 0; n < r.size(); ++n) out.add(convert<ReferenceComponent<To>>(r.component(n)));
  out.set_profile(r.profile());
  out.set_table(r.table());
  return out;
}

namespace {

/// The scenario's loop (Scenario::loop_settings, the one place) in Scalar.
template <typename Scalar>
LoopSettings<Scalar> loop_settings(const Scenario& sc) {
  return convert_loop_settings<Scalar>(sc.loop_settings());
}

}  // namespace

template <typename Scalar>
AnyController<Scalar> make_controller(const ControllerSpec& spec) {
  struct Make {
    AnyController<Scalar> operator()(const PidParameters<double>& p) const {
      return PidController<Scalar>(convert<PidParameters<Scalar>>(p));
    }
    AnyController<Scalar> operator()(const LqrSpec& p) const {
      return LqrController<Scalar>(convert<LqrParameters<Scalar>>(p.gains));
    }
    AnyController<Scalar> operator()(const SlidingModeParameters<double>& p) const {
      return SlidingModeController<Scalar>(convert<SlidingModeParameters<Scalar>>(p));
    }
  };
  return std::visit(Make{}, spec.parameters);
}

template <typename Scalar>
AnySensor<Scalar> make_sensor(const SensorSpec& spec) {
  if (spec.model == SensorModel::ideal) return IdealSensor<Scalar>();
  EncoderParameters<Scalar> encoder = convert<EncoderParameters<Scalar>>(spec.encoder);
  if (spec.counts_per_output_rev > 0) encoder.counts_per_rev = spec.counts_per_output_rev;  // a motor-side encoder
  return EncoderSensor<Scalar>(encoder);
}

template <typename Scalar>
std::vector<ReferenceSample<Scalar>> tabulated_reference(const Scenario& sc) {
  const LoopSettings<double> settings = sc.loop_settings();
  if (settings.sample_count() > kMaxTabulatedSamples) return {};
  std::vector<ReferenceSample<Scalar>> table(settings.sample_count());
  tabulate(convert_reference<Scalar>(sc.reference), settings.sample_time_s, std::span<ReferenceSample<Scalar>>(table));
  return table;
}
template <typename Scalar>
std::vector<ReferenceSample<Scalar>> reference_table(const Scenario& sc) {
  if (sc.controllers.size() < 2) return {};
  return tabulated_reference<Scalar>(sc);
}

template <typename Scalar>
ControllerResult run_controller(const Scenario& sc, std::size_t index, const SampleSink& sink, const RunPoll& poll,
                                ReferenceTable<Scalar> table) {
  const ControllerSpec& spec = sc.controllers.at(index);
  const LoopSettings<Scalar> settings = loop_settings<Scalar>(sc);
  std::vector<PlantChange<Scalar>> schedule;
  for (const auto& ev : sc.schedule) schedule.push_back({ev.at_s, convert<MotorParameters<Scalar>>(ev.parameters)});
  ClosedLoop<Scalar> loop(settings, make_sensor<Scalar>(sc.sensor), convert_reference<Scalar>(sc.reference),
                          make_controller<Scalar>(spec), schedule, sc.sensor.faults);
  loop.use_reference_table(table);
  ControllerResult result;
  result.spec = spec;
  for (const SegmentTiming& s : sc.move_segments()) result.moves.push_back(MoveFigures{s});
  MoveFiguresAccumulator moves(result.moves, sc.settling_band_fraction, settings.nominal_resistance_ohm,
                               settings.nominal_backemf_v_s_per_rad);
  if (poll && !loop.done()) poll();
  // Inlined into the loop: a call per sample cost more than the checks it makes. A run that writes
  // no series and has no moves gets a loop of its own, in which no call takes the record's address,
  // so that it lives in registers (the figures are the same).
  const auto on_sample = [&](const SampleRecord<Scalar>& r, auto writes) DCSERVO_ALWAYS_INLINE_LAMBDA {
    if constexpr (decltype(writes)::value) {
      if (sink) sink(signal_values(r));
      if (!result.moves.empty()) moves.add(r, settings.sample_time_s);
    }
    const Divergence d = divergence(r, loop.motor().state());
    if (d != Divergence::none && !result.diverged_at_s) result.diverged_at_s = double(r.t_s);
    if (d == Divergence::non_finite) return false;
    if (poll && loop.sample_index() % kPollSamples == 0 && !loop.done()) poll();
    return true;
  };
  if (sink || !result.moves.empty())
    result.figures = loop.run([&](const SampleRecord<Scalar>& r) DCSERVO_ALWAYS_INLINE_LAMBDA {
      return on_sample(r, std::true_type{});
    });
  else
    result.figures = loop.run([&](const SampleRecord<Scalar>& r) DCSERVO_ALWAYS_INLINE_LAMBDA {
      return on_sample(r, std::false_type{});
    });
  moves.finish();
  if (loop.sample_index() > 0)
    result.current_limit_fraction = double(loop.current_limited_samples()) / double(loop.sample_index());
  if (settings.compliance.has_play()) result.backlash = BacklashFigures{loop.motor().impacts(), loop.motor().impact_loss_j()};
  if (const auto* smc = std::get_if<SlidingModeController<Scalar>>(&loop.controller().variant()))
    if (const auto* robust = smc->estimator().robust()) result.robust_estimator_counters = robust->counters();
  return result;
}

template <typename Scalar>
ControllerResult run_controller(const Scenario& sc, std::size_t index, bool record, const RunPoll& poll,
                                ReferenceTable<Scalar> table) {
  if (!record) return run_controller<Scalar>(sc, index, SampleSink{}, poll, table);
  Trace trace;
  for (auto& c : trace.columns) c.reserve(sc.loop_settings().sample_count());
  ControllerResult result = run_controller<Scalar>(sc, index, [&trace](const SignalValues& values) {
    for (std::size_t j = 0; j < values.size(); ++j) trace.columns[j].push_back(values[j]);
  }, poll, table);
  result.trace = std::move(trace);
  return result;
}

template Reference<double> convert_reference<double>(const Reference<double>&);
template Reference<float> convert_reference<float>(const Reference<double>&);
template AnyController<double> make_controller<double>(const ControllerSpec&);
template AnyController<float> make_controller<float>(const ControllerSpec&);
template AnySensor<double> make_sensor<double>(const SensorSpec&);
template AnySensor<float> make_sensor<float>(const SensorSpec&);
template std::vector<ReferenceSample<double>> tabulated_reference<double>(const Scenario&);
template std::vector<ReferenceSample<float>> tabulated_reference<float>(const Scenario&);
template std::vector<ReferenceSample<double>> reference_table<double>(const Scenario&);
template std::vector<ReferenceSample<float>> reference_table<float>(const Scenario&);
template ControllerResult run_controller<double>(const Scenario&, std::size_t, bool, const RunPoll&, ReferenceTable<double>);
template ControllerResult run_controller<float>(const Scenario&, std::size_t, bool, const RunPoll&, ReferenceTable<float>);
template ControllerResult run_controller<double>(const Scenario&, std::size_t, const SampleSink&, const RunPoll&,
                                                 ReferenceTable<double>);
template ControllerResult run_controller<float>(const Scenario&, std::size_t, const SampleSink&, const RunPoll&,
                                                ReferenceTable<float>);

ScenarioResult run_scenario(const Scenario& scenario, bool record, const RunPoll& poll) {
  ScenarioResult out;
  out.scenario = scenario;
  const std::vector<ReferenceSample<double>> table = reference_table<double>(scenario);
  for (std::size_t n = 0; n < scenario.controllers.size(); ++n)
    out.controllers.push_back(run_controller<double>(scenario, n, record, poll, table));
  return out;
}

}  // namespace dcservo::io
