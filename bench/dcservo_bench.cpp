// dcservo_bench — nanoseconds per controller step (with its estimator), per
// plant sample, closed-loop simulated seconds per wall second, and the
// sixteen paper runs end to end, and CSV rows formatted per second. Run through scripts/bench.sh.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "paper_cases.hpp"

#include "dcservo/run/csv_series.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace {

using namespace dcservo;
using namespace dcservo::bench;

constexpr std::size_t kInputCount = 4096;  // power of two: index & (n − 1)

template <typename Scalar>
SlidingModeController<Scalar> paper_smc(bool adaptive) {
  return paper_controller_of<SlidingModeController<Scalar>, Scalar>(
      busiest_case(), adaptive ? io::ControllerType::smc_adaptive : io::ControllerType::smc_fixed);
}

/// Controller inputs recorded from a closed-loop run of case 2-2 (sine, disk)
/// with the adaptive SMC, so that every law and the RLS see realistic data.
template <typename Scalar>
const std::vector<ControlInput<Scalar>>& recorded_inputs() {
  static const std::vector<ControlInput<Scalar>> inputs = [] {
    std::vector<ControlInput<Scalar>> out;
    out.reserve(kInputCount);
    const auto& c = busiest_case();
    DcMotor<Scalar> motor(convert<MotorParameters<Scalar>>(c.scenario.motor), 10);
    auto smc = paper_smc<Scalar>(true);
    const auto ref = paper_reference<Scalar>(c);
    Scalar v = 0;
    for (std::size_t k = 0; k < kInputCount; ++k) {
      const auto& x = motor.state();
      ControlInput<Scalar> in{{x.angle_rad, x.velocity_rad_per_s}, ref.evaluate(Scalar(k * 1e-3)), v, Scalar(1e-3)};
      out.push_back(in);
      v = limit_voltage(smc.update(in), Scalar(5)).voltage_v;
      motor.step(v, Scalar(1e-3));
    }
    return out;
  }();
  return inputs;
}

template <typename Controller, typename Scalar>
void run_controller_steps(benchmark::State& state, Controller controller) {
  const auto& inputs = recorded_inputs<Scalar>();
  std::size_t k = 0;
  for (auto _ : state) {
    Scalar v = controller.update(inputs[k]);
    benchmark::DoNotOptimize(v);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <typename Scalar>
void BM_SmcAdaptive(benchmark::State& s) { run_controller_steps<SlidingModeController<Scalar>, Scalar>(s, paper_smc<Scalar>(true)); }
template <typename Scalar>
void BM_SmcFixed(benchmark::State& s) { run_controller_steps<SlidingModeController<Scalar>, Scalar>(s, paper_smc<Scalar>(false)); }
template <typename Scalar>
void BM_Pid(benchmark::State& s) {
  run_controller_steps<PidController<Scalar>, Scalar>(
      s, paper_controller_of<PidController<Scalar>, Scalar>(busiest_case(), io::ControllerType::pid));
}
template <typename Scalar>
void BM_Lqr(benchmark::State& s) {
  run_controller_steps<LqrController<Scalar>, Scalar>(
      s, paper_controller_of<LqrController<Scalar>, Scalar>(busiest_case(), io::ControllerType::lqr));
}
/// The same law behind the std::variant wrapper ClosedLoop uses.
template <typename Scalar>
void BM_AnyControllerSmcAdaptive(benchmark::State& s) {
  run_controller_steps<AnyController<Scalar>, Scalar>(s, AnyController<Scalar>(paper_smc<Scalar>(true)));
}
/// The estimator alone (RLS, Eqs. 5–15).
template <typename Scalar>
void BM_Rls(benchmark::State& state) {
  const auto& inputs = recorded_inputs<Scalar>();
  RlsMultiForgetting<Scalar> rls{RlsParameters<Scalar>{}};
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& in = inputs[k];
    benchmark::DoNotOptimize(rls.update(in.measurement.velocity_rad_per_s, in.previous_voltage_v, in.sample_time_s));
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_SmcAdaptive<double>);
BENCHMARK(BM_SmcAdaptive<float>);
BENCHMARK(BM_SmcFixed<double>);
BENCHMARK(BM_SmcFixed<float>);
BENCHMARK(BM_Pid<double>);
BENCHMARK(BM_Pid<float>);
BENCHMARK(BM_Lqr<double>);
BENCHMARK(BM_Lqr<float>);
BENCHMARK(BM_AnyControllerSmcAdaptive<double>);
BENCHMARK(BM_AnyControllerSmcAdaptive<float>);
BENCHMARK(BM_Rls<double>);
BENCHMARK(BM_Rls<float>);

/// One plant sample (Ts = 1 ms): arg 0 = RK4 with 10 substeps, 1 = exact ZOH,
/// 2 = RK4 with Coulomb friction (tanh; what exact_zoh falls back to).
template <typename Scalar>
void BM_PlantSample(benchmark::State& state) {
  auto p = qube_servo_2<Scalar>(Attachment::disk);
  const int mode = int(state.range(0));
  if (mode == 2) p.coulomb_friction_nm = Scalar(1e-3);
  DcMotor<Scalar> motor(p, 10, mode == 1 ? Integrator::exact_zoh : Integrator::rk4);
  motor.prepare(double(Scalar(1e-3)));
  const auto& inputs = recorded_inputs<Scalar>();
  std::size_t k = 0;
  for (auto _ : state) {
    motor.step(inputs[k].previous_voltage_v, Scalar(1e-3));
    benchmark::DoNotOptimize(motor.state());
    k = (k + 1) & (kInputCount - 1);
    if (k == 0) motor.reset();
  }
  state.SetLabel(mode == 0 ? "rk4x10" : (mode == 1 ? "exact_zoh" : "rk4x10+coulomb"));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantSample<double>)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_PlantSample<float>)->Arg(0)->Arg(1)->Arg(2);

/// Closed loop (ClosedLoop, case 2-2, adaptive SMC, 10 s), RK4 integrator:
/// counter sim_s_per_wall_s.
template <typename Scalar>
void BM_ClosedLoop(benchmark::State& state) {
  const auto integrator = state.range(0) == 1 ? Integrator::exact_zoh : Integrator::rk4;
  for (auto _ : state) benchmark::DoNotOptimize(run_closed_loop<Scalar>(busiest_case(), 1, integrator, 10.0));
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(10.0 * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(integrator == Integrator::rk4 ? "rk4x10" : "exact_zoh");
}
BENCHMARK(BM_ClosedLoop<double>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClosedLoop<float>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The same closed loop through the lean loop (bench/paper_cases.hpp), both integrators.
template <typename Scalar>
void BM_LeanLoop(benchmark::State& state) {
  const auto integrator = state.range(0) == 1 ? Integrator::exact_zoh : Integrator::rk4;
  for (auto _ : state) benchmark::DoNotOptimize(run_lean_paper<Scalar>(busiest_case(), 1, integrator, 10.0));
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(10.0 * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(integrator == Integrator::rk4 ? "rk4x10" : "exact_zoh");
}
BENCHMARK(BM_LeanLoop<double>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LeanLoop<float>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The sixteen paper runs (4 cases × 4 controllers × 10 s, ideal sensor), in double.
/// arg 0 = RK4, 1 = exact ZOH. Through ClosedLoop, each case's reference
/// tabulated once and shared by its four controllers (as io::run_scenario does).
void BM_PaperSixteenClosedLoop(benchmark::State& state) {
  const auto integrator = state.range(0) == 1 ? Integrator::exact_zoh : Integrator::rk4;
  for (auto _ : state)
    for (const auto& c : paper_cases()) benchmark::DoNotOptimize(run_case_closed_loop<double>(c, integrator, 10.0));
  state.SetLabel(integrator == Integrator::rk4 ? "rk4x10" : "exact_zoh");
}
BENCHMARK(BM_PaperSixteenClosedLoop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The sixteen runs through the lean loop, both integrators.
void BM_PaperSixteenLean(benchmark::State& state) {
  const auto integrator = state.range(0) == 1 ? Integrator::exact_zoh : Integrator::rk4;
  for (auto _ : state)
    for (const auto& c : paper_cases())
      for (std::size_t k = 0; k < c.scenario.controllers.size(); ++k)
        benchmark::DoNotOptimize(run_lean_paper<double>(c, k, integrator, 10.0));
  state.SetLabel(integrator == Integrator::rk4 ? "rk4x10" : "exact_zoh");
}
BENCHMARK(BM_PaperSixteenLean)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The sixteen runs as the CLI builds them: scenarios/paper/*.toml (compiled
/// in) through the loader, then ClosedLoop without recording. Parsing is
/// outside the timed region; building the loops is inside.
void BM_PaperSixteenFromScenarios(benchmark::State& state) {
  std::vector<io::Scenario> scenarios;
  for (const auto& e : io::paper_scenarios()) scenarios.push_back(io::load_scenario_string(e.text, e.path));
  std::size_t runs = 0;
  for (auto _ : state) {
    runs = 0;
    for (const auto& sc : scenarios) {
      const std::vector<ReferenceSample<double>> table = io::reference_table<double>(sc);
      for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
        ClosedLoop<double> loop(sc.loop_settings(), io::make_sensor<double>(sc.sensor), sc.reference,
                                io::make_controller<double>(sc.controllers[n]), sc.schedule);
        loop.use_reference_table(table);
        benchmark::DoNotOptimize(loop.run());
        ++runs;
      }
    }
  }
  state.counters["runs"] = double(runs);
}
BENCHMARK(BM_PaperSixteenFromScenarios)->Unit(benchmark::kMillisecond);

/// CSV rows per second as `dcservo run` streams them (csv_series.hpp): the
/// 10 000 samples of case 2-2 with the adaptive SMC (every column finite),
/// formatted into the bounded buffer; the blocks are discarded (no disk).
void BM_CsvRows(benchmark::State& state) {
  const auto& cases = io::paper_scenarios();
  const io::Scenario sc = io::load_scenario_string(cases.back().text, cases.back().path);
  std::vector<io::SignalValues> rows;
  std::size_t smc = 0;
  while (sc.controllers[smc].type() != io::ControllerType::smc_adaptive) ++smc;
  (void)io::run_controller<double>(sc, smc, [&rows](const io::SignalValues& v) { rows.push_back(v); });
  std::size_t bytes = 0;
  for (auto _ : state) {
    io::CsvSeriesWriter csv([&bytes](const char*, std::size_t size) { bytes += size; });
    for (const auto& r : rows) csv.add(r);
    csv.finish();
  }
  state.SetItemsProcessed(std::int64_t(state.iterations() * rows.size()));
  state.SetBytesProcessed(std::int64_t(bytes));
}
BENCHMARK(BM_CsvRows)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
