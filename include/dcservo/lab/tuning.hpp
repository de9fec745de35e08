// dcservo/lab/tuning.hpp — chooses every controller's gains (docs/model.md §12).
//
// For each controller of the scenario, with gains g:
//   J(g) = mean over the scenario set of (rms_error_deg + W·energy_paper_j),
// the set being the scenario and the `against` scenarios (each runs this
// controller on its own plant, sensor and reference), subject to
// saturation_fraction ≤ max_saturation and finite figures in every run; a
// violation costs kInfeasible + (excess saturation), so the optimiser sees a
// plateau it can leave. Gains: pid kp, ki, kd; lqr q[0], q[1] (r_weight is
// held: K depends on Q/R only); smc-fixed c, rho; smc-adaptive c, r, alpha,
// rho_min. Search in log(g) within documented bounds (gain_bounds; widened
// to hold the input's gains), by NLopt: a global stage GN_DIRECT_L
// (deterministic, global_evaluations_per_gain × dim evaluations) from which
// LN_BOBYQA polishes the best point found, the input's gains included
// (local_evaluations_per_gain × dim). Deterministic: both stages are; the
// seed is passed to nlopt::srand for any randomised variant. Controllers are
// tuned in parallel (parallel_for over controllers), each evaluation runs
// its scenarios in turn. The result never is worse than the input: if no
// point beats the input's J, the input's gains are kept.
// Pareto: every feasible evaluation is archived; for each W in pareto_weights
// the archive's best (mean rms, mean energy) is reported.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/run/run_warnings.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::io {

inline constexpr double kInfeasible = 1e6;

/// What J measures: rms_error_deg + W·energy_paper_j (SPEC 12), or, for move
/// and step scenarios, the mean settling time of the moves [s] + W·energy_paper_j
/// (W then in s/J; a segment that never settles counts its whole length).
enum class TuningObjective { rms_energy, settling };
constexpr auto enum_table(EnumTag<TuningObjective>) noexcept {
  return std::array{EnumText<TuningObjective>{"rms-energy", TuningObjective::rms_energy},
                    EnumText<TuningObjective>{"settling", TuningObjective::settling}};
}

struct TuningOptions {
  double energy_weight = 1.0;  // W [deg/J], or [s/J] with the settling objective
  TuningObjective objective = TuningObjective::rms_energy;
  double max_saturation = 0.5;
  int global_evaluations_per_gain = 150;
  int local_evaluations_per_gain = 50;
  std::uint64_t seed = 1;
  unsigned jobs = 0;  // 0: every hardware thread
  std::vector<double> pareto_weights{0.0, 0.1, 0.3, 1.0, 3.0, 10.0};
  /// Called after each evaluation (from any thread, serialised): evaluations so far, total planned.
  std::function<void(int, int)> progress;
};

/// The options of `dcservo tune` / dcservo.tune (command_options.hpp).
inline auto fields(FieldsOf<TuningOptions>) noexcept {
  using O = TuningOptions;
  namespace r = ranges;
  return std::tuple{
      field("energy_weight", &O::energy_weight, "deg/J", r::nonnegative,
            "W in J = rms_error_deg + W·energy_paper_j (s/J with the settling objective)"),
      field("objective", &O::objective, "", r::real,
            "rms-energy: J = rms_error_deg + W·energy_paper_j; settling: J = mean settling time of the moves [s] "
            "+ W·energy_paper_j (move or step scenarios)"),
      field("max_saturation", &O::max_saturation, "", r::closed(0.0, 1.0), "Largest saturation_fraction allowed"),
      field("global_evaluations_per_gain", &O::global_evaluations_per_gain, "", r::closed(1, 100000),
            "DIRECT-L evaluations per gain"),
      field("local_evaluations_per_gain", &O::local_evaluations_per_gain, "", r::closed(0, 100000),
            "BOBYQA evaluations per gain"),
      field("seed", &O::seed, "", r::nonnegative, "Seed (nlopt::srand)"),
      field("jobs", &O::jobs, "", r::closed(0, 4096), "Threads (0: every hardware thread)"),
      internal(&O::pareto_weights, "W of the Pareto points reported"),
      internal(&O::progress, "called after each evaluation"),
  };
}

/// One tunable gain of a controller type: its name in reports ("q[0]"), its
/// TOML key and element (−1: a scalar key), search bounds, and the member it is.
/// The elements of an array key are listed together, in element order.
struct TunableGain {
  ControllerType type;
  std::string_view name;
  std::string_view toml_key;
  int element;
  double lower, upper;
  double& (*member)(ControllerSpec&);
};
/// The tunable gains of `type`, in search order (the one list; src/lab/tuning.cpp).
[[nodiscard]] std::span<const TunableGain> tunable_gains(ControllerType type) noexcept;

struct GainBound {
  std::string name;
  double lower, upper;
};
/// The search bounds of a controller type's gains (log-space search).
[[nodiscard]] std::vector<GainBound> gain_bounds(ControllerType type);
[[nodiscard]] std::vector<double> get_gains(const ControllerSpec& spec);
/// Sets the gains (in gain_bounds order); LQR's K is solved again. Throws ConfigError.
void set_gains(ControllerSpec& spec, const std::vector<double>& gains, const Scenario& design);

struct Evaluation {
  std::vector<double> gains;
  double objective = 0.0, rms_error_deg = 0.0, energy_paper_j = 0.0, saturation_fraction = 0.0;
  double settling_time_s = 0.0;  // mean over scenarios of the mean over moving segments
  bool feasible = false;
};

struct ParetoPoint {
  double energy_weight, rms_error_deg, energy_paper_j;
  std::vector<double> gains;
};

struct ControllerTuning {
  std::string name;
  ControllerType type{};
  std::vector<GainBound> bounds;
  Evaluation initial, tuned;
  bool kept_input = false;
  int evaluations = 0, global_evaluations = 0, local_evaluations = 0;
  std::vector<ParetoPoint> pareto;
  std::vector<Evaluation> tried;  // every evaluation (for the report of a diverging scenario)
  /// 100·(J_before − J_after)/J_before; NaN (null in tuning.json) when the input
  /// gains are infeasible, whose J is a penalty, not an objective.
  [[nodiscard]] double objective_reduction_pct() const noexcept {
    return initial.feasible ? 100.0 * (initial.objective - tuned.objective) / initial.objective
                            : std::numeric_limits<double>::quiet_NaN();
  }
};

struct TuningResult {
  std::vector<std::string> scenarios;
  TuningOptions options;
  std::vector<ControllerTuning> controllers;
  double wall_time_s = 0.0;
  unsigned threads = 1;
  [[nodiscard]] bool any_infeasible() const;
};

/// J for one controller spec over the scenario set. `tables`, when not empty,
/// holds tabulated_reference(set[n]) for every n (simulation.hpp): the runs
/// read the reference from them instead of evaluating it (the same values).
[[nodiscard]] Evaluation evaluate(const ControllerSpec& spec, const std::vector<Scenario>& set, const TuningOptions& o,
                                  std::span<const std::vector<ReferenceSample<double>>> tables = {});

/// Tunes every controller of set[0] over set (set[0] = the scenario, the rest `against`).
[[nodiscard]] TuningResult tune(const std::vector<Scenario>& set, const TuningOptions& options);

/// tuned.toml: the scenario's TOML text with each controller's gains replaced
/// (edited through toml++); the caller reloads it through the normal loader.
[[nodiscard]] std::string tuned_toml(const std::string& scenario_toml, const TuningResult& result);
[[nodiscard]] nlohmann::json tuning_json(const TuningResult& result);
/// A tuned gain within this distance of a bound in log(gain) (0.1 %) sits on it.
inline constexpr double kGainOnBoundLogTolerance = 1e-3;
/// gain-on-bound warnings (run_warnings.hpp): tuned gains on their search bounds
/// (none for a controller that kept its input gains). In tuning.json's
/// "warnings" (only when there are) and on `dcservo tune`'s stderr.
[[nodiscard]] std::vector<RunWarning> gain_bound_warnings(const TuningResult& result);
/// pareto.csv: controller, type, energy_weight, rms_error_deg, energy_paper_j, gains.
[[nodiscard]] std::string pareto_csv(const TuningResult& result);

}  // namespace dcservo::io
