// dcservo/lab/motor_log.hpp — the log CSV of docs/model.md §11: what a lab
// records from an open-loop excitation or a closed-loop run.
//
// Columns (header row, any order, extra columns ignored): the one list
// kLogColumns below (name, unit, role, meaning). The reader's look-ups, its
// messages, write_motor_log's header, docs/model.md §11's table (a test
// compares it) and Python's dcservo.LOG_COLUMNS follow from it. In short:
// t_s and voltage_v, the angle from the first of encoder_counts, angle_rad,
// theta_meas_rad present, current_a optional; or, instead of voltage_v, a
// signed PWM duty column (LogReadOptions::duty_column):
//   voltage = duty / duty_full_scale · supply_voltage_v.
// A column that is a signal of a simulated run takes that signal's name from
// sample_record.hpp's list, so the CSV `dcservo run` writes is a log.
// Counts become angles as (counts + ½)·2π/counts_per_rev: the middle of the
// count, since an encoder reports floor(θ/Δ).
// read_motor_log throws LogError naming the file, row (1 = header) and column
// of the first problem; a returned MotorLog is valid for identification.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dcservo/sample_record.hpp"

namespace dcservo::io {

/// What a log column is to the reader.
enum class LogColumnRole {
  time,     // required: the sample instants
  voltage,  // required, unless a duty column replaces it
  counts,   // an angle source: integer encoder counts
  angle,    // an angle source: radians
  current,  // optional
};

/// One column of a log the reader knows.
struct MotorLogColumn {
  std::string_view name;
  std::string_view unit;
  LogColumnRole role;
  std::string_view meaning;
};

/// Every column the reader knows, in the order a log is written; the angle
/// sources (counts, angle) in the order of preference: the first present is
/// the angle, and an angle_rad beside encoder_counts must agree with it.
inline constexpr std::array kLogColumns{
    MotorLogColumn{signal_name(&SampleRecord<double>::t_s), "s", LogColumnRole::time,
        "sample instant t_k, increasing; steps may be uneven, a gap over 5× the median step is refused"},
    MotorLogColumn{signal_name(&SampleRecord<double>::voltage_v), "V", LogColumnRole::voltage,
        "the voltage applied over [t_k, t_{k+1})"},
    MotorLogColumn{"encoder_counts", "count", LogColumnRole::counts,
        "integer counts, `--counts-per-rev` per turn (default 2048)"},
    MotorLogColumn{"angle_rad", "rad", LogColumnRole::angle, "the measured angle"},
    MotorLogColumn{signal_name(&SampleRecord<double>::theta_meas_rad), "rad", LogColumnRole::angle,
        "the measured angle of a `dcservo run` CSV"},
    MotorLogColumn{signal_name(&SampleRecord<double>::current_a), "A", LogColumnRole::current, "armature current"},
};

/// The first column of `role` in kLogColumns (every role has one).
[[nodiscard]] constexpr const MotorLogColumn& motor_log_column(LogColumnRole role) noexcept {
  for (const MotorLogColumn& c : kLogColumns)
    if (c.role == role) return c;
  return kLogColumns.front();  // not reached: the static_assert below
}
static_assert([] {
  for (LogColumnRole r : {LogColumnRole::time, LogColumnRole::voltage, LogColumnRole::counts, LogColumnRole::angle,
                          LogColumnRole::current}) {
    bool found = false;
    for (const MotorLogColumn& c : kLogColumns) found = found || (c.role == r && !c.name.empty());
    if (!found) return false;
  }
  return true;
}(), "every role has a named column in kLogColumns");
/// Whether a column of this role can be the log's angle.
[[nodiscard]] constexpr bool is_angle_source(LogColumnRole role) noexcept {
  return role == LogColumnRole::counts || role == LogColumnRole::angle;
}
/// The angle sources' names in order of preference, for messages: "encoder_counts, angle_rad or theta_meas_rad".
[[nodiscard]] std::string log_angle_sources(std::string_view separator = ", ", std::string_view last_separator = " or ");
/// What the reader needs of a column, as docs/model.md §11's table says it: "required",
/// "required, unless --duty-column", "the angle, choice 2 of 3", "optional".
[[nodiscard]] std::string log_column_need(const MotorLogColumn& column);
/// docs/model.md §11's table row of a column: | `name` | unit | need | meaning |
[[nodiscard]] std::string log_column_doc_row(const MotorLogColumn& column);

/// Fewest rows identification accepts.
inline constexpr std::size_t kMinLogRows = 100;

struct MotorLog {
  std::vector<double> time_s;
  std::vector<double> voltage_v;
  std::vector<double> angle_rad;
  std::vector<double> current_a;  // empty when the log has none
  /// Set when the angle came from encoder_counts (or should be written as counts).
  std::optional<int> counts_per_rev;
  double sample_time_s = 0.0;
  /// The steps t_{k+1} − t_k seen (validate_motor_log): smallest, largest, median;
  /// even: all within 0.1 % of the mean step (the model then uses one step).
  double step_min_s = 0.0, step_max_s = 0.0, step_median_s = 0.0;
  bool even = true;
  [[nodiscard]] std::size_t size() const noexcept { return time_s.size(); }
};

/// A log the identification cannot use: file, row, column and the problem.
class LogError : public std::runtime_error {
 public:
  explicit LogError(const std::string& message) : std::runtime_error(message) {}
};

struct LogReadOptions {
  int counts_per_rev = 2048;
  /// |v| at or above this counts as saturated (a log of only saturated samples is refused).
  double voltage_limit_v = 5.0;
  /// A signed PWM duty column to read instead of voltage_v (empty: none).
  std::string duty_column;
  /// The duty that means the full supply (255 for an 8-bit analogWrite).
  double duty_full_scale = 255.0;
  /// The supply the duty is a fraction of [V] (required with duty_column).
  double supply_voltage_v = 0.0;
};

/// Parses and validates a log. `source` names the file in messages. Throws LogError.
[[nodiscard]] MotorLog parse_motor_log(std::istream& in, const std::string& source, const LogReadOptions& options = {});
[[nodiscard]] MotorLog read_motor_log(const std::filesystem::path& path, const LogReadOptions& options = {});
/// Checks the rules of docs/model.md §11 on an in-memory log (sizes, finiteness,
/// increasing time without a gap over 5× the median step, excitation,
/// saturation). Throws LogError naming the row.
void validate_motor_log(const MotorLog& log, const std::string& source, double voltage_limit_v = 5.0);
/// validate_motor_log, then the step statistics (step_*_s, even) and sample_time_s (the mean step) set.
void measure_time_steps(MotorLog& log);

/// Writes the log CSV: the time, the voltage, the counts (when counts_per_rev is set) or the radian angle,
/// the current if present (kLogColumns' names).
void write_motor_log(std::ostream& out, const MotorLog& log);

}  // namespace dcservo::io
