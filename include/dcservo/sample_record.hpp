// dcservo/sample_record.hpp — everything known about sample k of a run, and
// the one list of its signals (CSV columns, plots, Python), `signal_columns()`.
//
// Each signal is listed once: column name, the member of SampleRecord it reads
// (or, for a value computed from the record, the function that computes it),
// unit and meaning. kSignalNames, signal_values, kTerminalVoltageColumn, the
// CSV header, docs/scenario.md's column table (a test compares it) and the
// Python SIGNAL_NAMES and signal dicts all follow from that list. The
// controller's own signals (ControllerSignals) name their columns through
// `controller_signal_columns()`, by the record member they are copied into.
//
// Energies are cumulative: energy_paper_j = Σ_{j≤k} (Eq. 40 term j);
// energy_electrical_j = ∫₀^{t_{k+1}} v i dt (after the hold of v(k)), so the
// last row equals the summary figures.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "dcservo/control_input.hpp"

namespace dcservo {

/// Fault flags of one sample (bitmask).
enum FaultFlag : std::uint32_t {
  kFaultNone = 0,
  kFaultNonFiniteCommand = 1u << 0,   // v_cmd non-finite → v = 0
  kFaultBadVoltageLimit = 1u << 1,    // V_max non-finite or ≤ 0 → v = 0
  kFaultNonFiniteMeasurement = 1u << 2,
  kFaultStuckMeasurement = 1u << 3,
  kFaultGlitchMeasurement = 1u << 4,
  kFaultSampleJitter = 1u << 5,       // the sampling instant was off by δ_k ≠ 0
  kFaultVoltageLimitDrop = 1u << 6,   // a schedule change lowered V_max at this sample
};

template <typename Scalar>
struct SampleRecord {
  Scalar t_s;
  Scalar theta_ref_rad, omega_ref_rad_per_s, alpha_ref_rad_per_s2;
  Scalar theta_rad, omega_rad_per_s, current_a;                  // truth at t_k
  Scalar theta_meas_rad, omega_meas_rad_per_s;                   // what the controller saw
  Scalar voltage_cmd_v, voltage_v;                               // v_cmd(k), applied v(k)
  Scalar e1_rad, e2_rad_per_s;                                   // controller's e₁, e₂
  Scalar sigma, rho;                                             // σ, ρ (NaN if n/a)
  Scalar a_hat_per_s, b_hat;                                     // Â, B̂ (NaN if n/a)
  Scalar a_true_per_s, b_true;                                   // A, B in force at t_k
  Scalar energy_paper_j, energy_electrical_j;                    // cumulative
  std::uint32_t faults;
  Scalar d_hat_rad_per_s2;                                       // d̂ (robust estimator; NaN if n/a)
  Scalar period_s;                                               // true period integrated (Ts + jitter)
  Scalar voltage_terminal_v;                                     // what the driver put on the motor
};

// ---------------------------------------------------------------- the signal list

/// One signal read from a member of S.
template <typename S, typename M>
struct SignalColumn {
  std::string_view name;
  M S::*member;
  std::string_view unit;
  std::string_view meaning;
};

/// One signal computed from the whole of S (no member of its own) by `value`,
/// a stateless callable (so that the compiler inlines it).
template <typename S, typename F>
struct ComputedColumn {
  std::string_view name;
  F value;
  std::string_view unit;
  std::string_view meaning;
};

template <typename S, typename M>
constexpr SignalColumn<S, M> signal_column(std::string_view name, M S::*member, std::string_view unit,
                                           std::string_view meaning) noexcept {
  return {name, member, unit, meaning};
}

template <typename S, typename F>
constexpr ComputedColumn<S, F> computed_column(std::string_view name, F value, std::string_view unit,
                                               std::string_view meaning) noexcept {
  return {name, value, unit, meaning};
}

/// true_error_deg: (θ_d(t_k) − θ(t_k))·180/π of the true angle.
template <typename Scalar>
[[nodiscard]] constexpr double true_error_deg(const SampleRecord<Scalar>& r) noexcept {
  return (double(r.theta_ref_rad) - double(r.theta_rad)) * 57.29577951308232;
}

/// The signals of a sample, in CSV column order.
template <typename Scalar>
[[nodiscard]] constexpr auto signal_columns() noexcept {
  using R = SampleRecord<Scalar>;
  return std::tuple{
      signal_column("t_s", &R::t_s, "s", "t_k = k·Ts"),
      signal_column("theta_ref_rad", &R::theta_ref_rad, "rad", "θ_d(t_k)"),
      signal_column("omega_ref_rad_per_s", &R::omega_ref_rad_per_s, "rad/s", "ω_d(t_k)"),
      signal_column("alpha_ref_rad_per_s2", &R::alpha_ref_rad_per_s2, "rad/s²", "ω̇_d(t_k)"),
      signal_column("theta_rad", &R::theta_rad, "rad", "true θ(t_k)"),
      signal_column("omega_rad_per_s", &R::omega_rad_per_s, "rad/s", "true ω(t_k)"),
      signal_column("current_a", &R::current_a, "A", "true i(t_k)"),
      signal_column("theta_meas_rad", &R::theta_meas_rad, "rad", "θ_m(k), what the controller saw"),
      signal_column("omega_meas_rad_per_s", &R::omega_meas_rad_per_s, "rad/s", "ω_m(k), what the controller saw"),
      signal_column("voltage_cmd_v", &R::voltage_cmd_v, "V", "v_cmd(k)"),
      signal_column("voltage_v", &R::voltage_v, "V", "applied v(k) = clamp(v_cmd(k), ±V_max)"),
      signal_column("voltage_terminal_v", &R::voltage_terminal_v, "V",
             "what the driver puts on the motor (docs/model.md §4, Driver); only with a `[driver]` or a gear"),
      signal_column("e1_rad", &R::e1_rad, "rad", "e₁ = θ_d − θ_m as the controller computed it"),
      signal_column("e2_rad_per_s", &R::e2_rad_per_s, "rad/s", "e₂ = ω_d − ω_m"),
      signal_column("sigma", &R::sigma, "rad/s", "σ = e₂ + c e₁ (SMC)"),
      signal_column("rho", &R::rho, "rad/s²", "switching gain ρ (SMC)"),
      signal_column("a_hat_per_s", &R::a_hat_per_s, "1/s", "Â (SMC)"),
      signal_column("b_hat", &R::b_hat, "rad/s²/V", "B̂ as estimated, before projection (SMC)"),
      signal_column("a_true_per_s", &R::a_true_per_s, "1/s", "A of the plant in force at t_k"),
      signal_column("b_true", &R::b_true, "rad/s²/V", "B of the plant in force at t_k"),
      signal_column("energy_paper_j", &R::energy_paper_j, "J",
             "cumulative Eq. 40: Σ_{j≤k} v(j)(v(j) − k_m ω_m(j))/R · Ts"),
      signal_column("energy_electrical_j", &R::energy_electrical_j, "J",
             "cumulative ∫₀^{t_{k+1}} v·i dt (after the hold of v(k))"),
      computed_column<R>("true_error_deg", [](const R& r) noexcept { return true_error_deg(r); }, "°",
                         "(θ_d(t_k) − θ(t_k))·180/π"),
      signal_column("faults", &R::faults, "1",
             "bitmask of `FaultFlag` (sample_record.hpp): 1 non-finite command, 2 bad voltage limit, 4 non-finite "
             "measurement, 8 stuck, 16 glitch, 32 sample jitter, 64 voltage-limit drop"),
      signal_column("d_hat_rad_per_s2", &R::d_hat_rad_per_s2, "rad/s²", "load estimate d̂ of the `robust` estimator"),
      signal_column("period_s", &R::period_s, "s", "the period actually integrated for this sample (Ts, or Ts plus jitter)"),
  };
}

template <typename Scalar>
inline constexpr auto kSignalColumns = signal_columns<Scalar>();

inline constexpr std::size_t kSignalCount = std::tuple_size_v<decltype(kSignalColumns<double>)>;

/// The value of one column for record r.
template <typename S, typename M>
[[nodiscard]] constexpr double column_value(const SignalColumn<S, M>& c, const S& r) noexcept {
  return double(r.*c.member);
}
template <typename S, typename F>
[[nodiscard]] constexpr double column_value(const ComputedColumn<S, F>& c, const S& r) noexcept {
  return c.value(r);
}

/// The column names, their units and meanings, in order.
inline constexpr std::array<std::string_view, kSignalCount> kSignalNames = std::apply(
    [](const auto&... c) { return std::array<std::string_view, kSignalCount>{c.name...}; }, kSignalColumns<double>);
inline constexpr std::array<std::string_view, kSignalCount> kSignalUnits = std::apply(
    [](const auto&... c) { return std::array<std::string_view, kSignalCount>{c.unit...}; }, kSignalColumns<double>);
inline constexpr std::array<std::string_view, kSignalCount> kSignalMeanings = std::apply(
    [](const auto&... c) { return std::array<std::string_view, kSignalCount>{c.meaning...}; }, kSignalColumns<double>);

/// The values of a record in the order of kSignalNames.
template <typename Scalar>
[[nodiscard]] constexpr std::array<double, kSignalCount> signal_values(const SampleRecord<Scalar>& r) noexcept {
  return std::apply([&](const auto&... c) { return std::array<double, kSignalCount>{column_value(c, r)...}; },
                    kSignalColumns<Scalar>);
}

/// True when column c reads `member`.
template <typename S, typename M, typename N>
[[nodiscard]] constexpr bool reads(const SignalColumn<S, M>& c, N S::*member) noexcept {
  if constexpr (std::is_same_v<M, N>) return c.member == member;
  return false;
}
template <typename S, typename F, typename N>
[[nodiscard]] constexpr bool reads(const ComputedColumn<S, F>&, N S::*) noexcept {
  return false;
}

/// The column that reads `member` of the record; kSignalCount when none does.
template <typename Scalar, typename M>
[[nodiscard]] constexpr std::size_t signal_index(M SampleRecord<Scalar>::*member) noexcept {
  std::size_t found = kSignalCount, n = 0;
  std::apply([&](const auto&... c) { ((found = found == kSignalCount && reads(c, member) ? n : found, ++n), ...); },
             kSignalColumns<Scalar>);
  return found;
}

/// The name of the column that reads `member` (one name per quantity: the rt log and Python use it too).
template <typename Scalar, typename M>
[[nodiscard]] constexpr std::string_view signal_name(M SampleRecord<Scalar>::*member) noexcept {
  const std::size_t n = signal_index(member);
  return n < kSignalCount ? kSignalNames[n] : std::string_view{};
}

/// The column of voltage_terminal_v in kSignalNames: written to a CSV only for a
/// scenario with a gear or a [driver] (docs/model.md §10).
inline constexpr std::size_t kTerminalVoltageColumn = signal_index(&SampleRecord<double>::voltage_terminal_v);
static_assert(kTerminalVoltageColumn < kSignalCount);

// ---------------------------------------------------------------- the controller's signals

/// One member of ControllerSignals and the record member it is copied into (whose column names it).
template <typename Scalar>
struct ControllerSignalColumn {
  Scalar ControllerSignals<Scalar>::*from;
  Scalar SampleRecord<Scalar>::*to;
};

/// Every member of ControllerSignals, in the order of their columns.
template <typename Scalar>
[[nodiscard]] constexpr auto controller_signal_columns() noexcept {
  using C = ControllerSignals<Scalar>;
  using R = SampleRecord<Scalar>;
  return std::array{
      ControllerSignalColumn<Scalar>{&C::e1_rad, &R::e1_rad},
      ControllerSignalColumn<Scalar>{&C::e2_rad_per_s, &R::e2_rad_per_s},
      ControllerSignalColumn<Scalar>{&C::sigma, &R::sigma},
      ControllerSignalColumn<Scalar>{&C::rho, &R::rho},
      ControllerSignalColumn<Scalar>{&C::a_hat_per_s, &R::a_hat_per_s},
      ControllerSignalColumn<Scalar>{&C::b_hat, &R::b_hat},
      ControllerSignalColumn<Scalar>{&C::d_hat_rad_per_s2, &R::d_hat_rad_per_s2},
  };
}

template <typename Scalar>
inline constexpr auto kControllerSignalColumns = controller_signal_columns<Scalar>();

/// Copies the controller's signals into their members of the record.
template <typename Scalar>
constexpr void copy_controller_signals(SampleRecord<Scalar>& r, const ControllerSignals<Scalar>& s) noexcept {
  constexpr auto& list = kControllerSignalColumns<Scalar>;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((r.*list[I].to = s.*list[I].from), ...);
  }(std::make_index_sequence<list.size()>{});
}

}  // namespace dcservo
