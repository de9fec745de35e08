// dcservo/io/motor_log.hpp — the log CSV of docs/model.md §11: what a lab
// records from an open-loop excitation or a closed-loop run.
//
// Columns (header row, any order, extra columns ignored):
//   t_s        sample instant [s], strictly increasing; steps may be uneven (a
//              board's loop), but a gap over 5× the median step is refused
//   voltage_v  voltage applied over [t_k, t_k+1) [V]
//   encoder_counts (integer counts), else angle_rad [rad], else
//              theta_meas_rad [rad] (the measured angle of a `dcservo run` CSV)
//   current_a  optional armature current [A]
//   or, instead of voltage_v, a signed PWM duty column (LogReadOptions::duty_column):
//              voltage = duty / duty_full_scale · supply_voltage_v
// Counts become angles as (counts + ½)·2π/counts_per_rev: the middle of the
// count, since an encoder reports floor(θ/Δ).
// read_motor_log throws LogError naming the file, row (1 = header) and column
// of the first problem; a returned MotorLog is valid for identification.
#pragma once

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dcservo::io {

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

/// Writes the log CSV: t_s, voltage_v, encoder_counts (when counts_per_rev is set) or angle_rad, current_a if present.
void write_motor_log(std::ostream& out, const MotorLog& log);

}  // namespace dcservo::io
