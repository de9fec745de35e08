// dcservo/figures.hpp — the figures of merit of a run (docs/model.md §9) and
// the one list of them, `figure_columns()`.
//
// Each figure is listed once: its key (summary.json, runs.csv, Python's
// `figures`), the member of Figures it reads, unit, meaning, and what it
// needs: an estimator (null in JSON and empty in runs.csv without one) or the
// simulated truth (left out of a measured run's summary, `dcservo rt`).
// figures_json, runs.csv's columns and row cells, rt's measured figures and
// docs/scenario.md's table (a test compares it) follow from that list.
// How the figures are computed: metrics.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>

namespace dcservo {

struct Figures {
  double rms_error_deg = 0, max_abs_error_deg = 0;
  double energy_paper_j = 0, energy_electrical_j = 0;
  double mean_abs_voltage_v = 0, chattering_v = 0, saturation_fraction = 0;
  bool has_estimates = false;
  double final_a_hat_per_s = 0, final_b_hat = 0, mean_a_hat_per_s = 0, mean_b_hat = 0;
  double final_a_error_pct = 0, final_b_error_pct = 0, mean_a_error_pct = 0, mean_b_error_pct = 0;
  double estimate_error_a_pct = 0, estimate_error_b_pct = 0;
  std::uint64_t fault_count = 0;
  std::uint64_t samples = 0;
};

/// What a figure needs besides the run's samples.
enum class FigureNeeds {
  nothing,
  estimator,            // an SMC's estimator: undefined (null) without one
  truth,                // the simulated truth (the current)
  estimator_and_truth,  // both (an estimate against the true A or B)
};

/// One figure: key, the member of Figures it reads (double or count), unit, meaning, needs.
template <typename M>
struct FigureColumn {
  std::string_view name;
  M Figures::*member;
  std::string_view unit;
  std::string_view meaning;
  FigureNeeds needs = FigureNeeds::nothing;
  /// Undefined without an estimator (null in JSON, empty in runs.csv).
  [[nodiscard]] constexpr bool needs_estimator() const noexcept {
    return needs == FigureNeeds::estimator || needs == FigureNeeds::estimator_and_truth;
  }
  /// Not known from a measured run (dcservo rt leaves it out).
  [[nodiscard]] constexpr bool needs_truth() const noexcept {
    return needs == FigureNeeds::truth || needs == FigureNeeds::estimator_and_truth;
  }
};

template <typename M>
constexpr FigureColumn<M> figure(std::string_view name, M Figures::*member, std::string_view unit,
                                 std::string_view meaning, FigureNeeds needs = FigureNeeds::nothing) noexcept {
  return {name, member, unit, meaning, needs};
}

/// Every figure, in runs.csv's column order.
[[nodiscard]] constexpr auto figure_columns() noexcept {
  using F = Figures;
  constexpr FigureNeeds estimator = FigureNeeds::estimator, truth = FigureNeeds::truth,
                        both = FigureNeeds::estimator_and_truth;
  return std::tuple{
      figure("rms_error_deg", &F::rms_error_deg, "°", "√(mean_k (θ_d(t_k) − θ(t_k))²), true angle θ"),
      figure("max_abs_error_deg", &F::max_abs_error_deg, "°", "max_k |θ_d(t_k) − θ(t_k)|"),
      figure("energy_paper_j", &F::energy_paper_j, "J",
             "Eq. 40: Σ_k v(k)(v(k) − k_m ω_m(k))/R · Ts with the preset's nominal R, k_m and the *measured* ω_m"),
      figure("energy_electrical_j", &F::energy_electrical_j, "J", "∫₀^{N·Ts} v·i dt of the simulated current", truth),
      figure("mean_abs_voltage_v", &F::mean_abs_voltage_v, "V", "mean_k |v(k)|"),
      figure("chattering_v", &F::chattering_v, "V", "Σ_k |v(k) − v(k−1)|"),
      figure("saturation_fraction", &F::saturation_fraction, "1", "share of samples with |v_cmd(k)| > V_max"),
      figure("final_a_hat_per_s", &F::final_a_hat_per_s, "1/s", "Â at the last sample (SMC only, else `null`)", estimator),
      figure("final_b_hat", &F::final_b_hat, "rad/s²/V", "B̂ at the last sample (SMC only, else `null`)", estimator),
      figure("mean_a_hat_per_s", &F::mean_a_hat_per_s, "1/s", "mean of Â over the run (SMC only)", estimator),
      figure("mean_b_hat", &F::mean_b_hat, "rad/s²/V", "mean of B̂ over the run (SMC only)", estimator),
      figure("final_a_error_pct", &F::final_a_error_pct, "%", "|Â − A|/A at the last sample, against the A in force", both),
      figure("final_b_error_pct", &F::final_b_error_pct, "%", "|B̂ − B|/B at the last sample, against the B in force", both),
      figure("mean_a_error_pct", &F::mean_a_error_pct, "%", "|Â − A|/A averaged over the run", both),
      figure("mean_b_error_pct", &F::mean_b_error_pct, "%", "|B̂ − B|/B averaged over the run", both),
      figure("estimate_error_a_pct", &F::estimate_error_a_pct, "%",
             "|Â − A|/A averaged over the second half (k ≥ N/2)", both),
      figure("estimate_error_b_pct", &F::estimate_error_b_pct, "%",
             "|B̂ − B|/B averaged over the second half (k ≥ N/2)", both),
      figure("fault_count", &F::fault_count, "1", "samples with any fault flag"),
      figure("samples", &F::samples, "1", "N"),
  };
}

inline constexpr auto kFigureColumns = figure_columns();
inline constexpr std::size_t kFigureCount = std::tuple_size_v<decltype(kFigureColumns)>;

/// Calls fn(column) for each figure, in order.
template <typename Fn>
constexpr void for_each_figure(Fn&& fn) {
  std::apply([&](const auto&... c) { (fn(c), ...); }, kFigureColumns);
}

}  // namespace dcservo
