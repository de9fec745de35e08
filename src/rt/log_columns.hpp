// rt/log_columns.hpp — the columns of `dcservo rt`'s log.csv, one list
// (docs/hardware.md, Outputs): name, the member of LogValues it reads, how it
// is printed, meaning. The header, every row and docs/hardware.md's table (a
// test compares it) follow from it. A column that is a signal of a simulated
// run takes that signal's name from sample_record.hpp's list (one name per
// quantity); the measured angle's columns (`encoder_counts`, `angle_rad`) take
// theirs from the identify log's list (dcservo/lab/motor_log.hpp kLogColumns,
// docs/model.md §11), so the log is one `dcservo identify` reads; the rest are
// the loop's timing and link.
// Formatting is allocation-free (the log writer's thread formats each row into a fixed buffer).
#pragma once

#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "dcservo/lab/motor_log.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo::rt {

/// One row of log.csv as values: a HardwareLoop sample and when it ran.
struct LogValues {
  double t_s = 0, voltage_v = 0;
  std::int64_t encoder_counts = 0;
  double angle_rad = 0, omega_meas_rad_per_s = 0;
  double theta_ref_rad = 0, omega_ref_rad_per_s = 0, error_rad = 0;
  double voltage_cmd_v = 0, sigma = 0, rho = 0, a_hat_per_s = 0, b_hat = 0;
  double hw_time_s = 0, wake_latency_us = 0, period_us = 0, work_us = 0;
  int link_status = 0;
  std::uint32_t hw_faults = 0, faults = 0;
};

/// How a number is printed: `digits` significant digits (%.*g), or `digits` decimals when `fixed` (%.*f).
/// Integers print in full.
template <typename M>
struct LogColumn {
  std::string_view name;
  M LogValues::*member;
  std::string_view meaning;
  int digits = 9;
  bool fixed = false;
};

template <typename M>
constexpr LogColumn<M> log_column(std::string_view name, M LogValues::*member, std::string_view meaning, int digits = 9,
                                  bool fixed = false) noexcept {
  return {name, member, meaning, digits, fixed};
}

/// Every column of log.csv, in order: docs/model.md §11's first (t_s, voltage_v, encoder_counts, angle_rad).
[[nodiscard]] constexpr auto log_columns() noexcept {
  using V = LogValues;
  using R = SampleRecord<double>;
  return std::tuple{
      log_column(signal_name(&R::t_s), &V::t_s, "k·Ts", 10),
      log_column(signal_name(&R::voltage_v), &V::voltage_v, "the voltage the board holds over [t_k, t_{k+1})"),
      log_column(io::motor_log_column(io::LogColumnRole::counts).name, &V::encoder_counts,
                 "counts read at sample k (the last ones when no answer came)"),
      log_column(io::motor_log_column(io::LogColumnRole::angle).name, &V::angle_rad, "θ_m = counts·2π/counts_per_rev"),
      log_column(signal_name(&R::omega_meas_rad_per_s), &V::omega_meas_rad_per_s, "ω_m from the encoder filter"),
      log_column(signal_name(&R::theta_ref_rad), &V::theta_ref_rad, "θ_d"),
      log_column(signal_name(&R::omega_ref_rad_per_s), &V::omega_ref_rad_per_s, "ω_d"),
      log_column("error_rad", &V::error_rad, "θ_d − θ_m"),
      log_column(signal_name(&R::voltage_cmd_v), &V::voltage_cmd_v, "the controller's v_cmd (before the limiter)"),
      log_column(signal_name(&R::sigma), &V::sigma, "σ (NaN where undefined)"),
      log_column(signal_name(&R::rho), &V::rho, "ρ (NaN where undefined)"),
      log_column(signal_name(&R::a_hat_per_s), &V::a_hat_per_s, "Â (NaN where undefined)"),
      log_column(signal_name(&R::b_hat), &V::b_hat, "B̂ (NaN where undefined)"),
      log_column("hw_time_s", &V::hw_time_s, "when the board latched the counts (its clock)"),
      log_column("wake_latency_us", &V::wake_latency_us, "wake-up − (t₀ + k·Ts)", 3, true),
      log_column("period_us", &V::period_us, "wake-up(k) − wake-up(k−1)", 3, true),
      log_column("work_us", &V::work_us, "read + compute + write", 3, true),
      log_column("link_status", &V::link_status, "0 ok, 1 no answer, 2 disconnected"),
      log_column("hw_faults", &V::hw_faults, "board fault bits"),
      log_column(signal_name(&R::faults), &V::faults, "limiter flags (`FaultFlag`, sample_record.hpp)"),
  };
}

inline constexpr auto kLogColumns = log_columns();
inline constexpr std::size_t kLogColumnCount = std::tuple_size_v<decltype(kLogColumns)>;

/// Calls fn(column) for each column, in order.
template <typename Fn>
constexpr void for_each_log_column(Fn&& fn) {
  std::apply([&](const auto&... c) { (fn(c), ...); }, kLogColumns);
}

/// The header line of log.csv (with '\n').
[[nodiscard]] inline std::string log_header() {
  std::string s;
  for_each_log_column([&](const auto& c) {
    if (!s.empty()) s += ',';
    s += c.name;
  });
  return s + '\n';
}

/// Formats one row (with '\n') into out[0, size): its length, or −1 when it does not fit.
[[nodiscard]] inline int format_log_row(const LogValues& v, char* out, std::size_t size) noexcept {
  std::size_t n = 0;
  bool fits = true;
  for_each_log_column([&](const auto& c) {
    if (!fits) return;
    const auto x = v.*c.member;
    char* at = out + n;
    const std::size_t room = size - n;
    const char* sep = n == 0 ? "" : ",";
    int w = 0;
    if constexpr (std::is_same_v<decltype(x), const std::int64_t>) w = std::snprintf(at, room, "%s%" PRId64, sep, x);
    else if constexpr (std::is_same_v<decltype(x), const int>) w = std::snprintf(at, room, "%s%d", sep, x);
    else if constexpr (std::is_same_v<decltype(x), const std::uint32_t>) w = std::snprintf(at, room, "%s%u", sep, x);
    else if (c.fixed) w = std::snprintf(at, room, "%s%.*f", sep, c.digits, x);
    else w = std::snprintf(at, room, "%s%.*g", sep, c.digits, x);
    if (w < 0 || std::size_t(w) >= room) fits = false;
    else n += std::size_t(w);
  });
  if (!fits || n + 1 >= size) return -1;
  out[n++] = '\n';
  out[n] = '\0';
  return int(n);
}

}  // namespace dcservo::rt
