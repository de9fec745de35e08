#include "dcservo/lab/motor_log.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {

namespace {


/// Integers of a double are exact up to 2^53.
constexpr double kMaxExactCount = 9007199254740992.0;

std::string text_of_count(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

std::string where(const std::string& source, std::size_t row, const std::string& column) {
  std::string s = source + ": row " + std::to_string(row);
  if (!column.empty()) s += ", column '" + column + "'";
  return s + ": ";
}

// The columns of each role (motor_log.hpp's list).
constexpr const MotorLogColumn& kTime = motor_log_column(LogColumnRole::time);
constexpr const MotorLogColumn& kVoltage = motor_log_column(LogColumnRole::voltage);
constexpr const MotorLogColumn& kCounts = motor_log_column(LogColumnRole::counts);
constexpr const MotorLogColumn& kAngle = motor_log_column(LogColumnRole::angle);
constexpr const MotorLogColumn& kCurrent = motor_log_column(LogColumnRole::current);

std::string name_of(const MotorLogColumn& c) { return std::string(c.name); }

/// "t_s, voltage_v and encoder_counts, angle_rad or theta_meas_rad": what a header must name.
std::string header_rule() {
  return "the header must name " + name_of(kTime) + ", " + name_of(kVoltage) + " and " + log_angle_sources();
}

/// "t_s,voltage_v,encoder_counts|angle_rad|theta_meas_rad[,current_a]": a header row, as a pattern.
std::string header_pattern() {
  return name_of(kTime) + "," + name_of(kVoltage) + "," + log_angle_sources("|", "|") + "[," +
         name_of(kCurrent) + "]";
}

}  // namespace

std::string log_angle_sources(std::string_view separator, std::string_view last_separator) {
  std::vector<std::string_view> names;
  for (const MotorLogColumn& c : kLogColumns)
    if (is_angle_source(c.role)) names.push_back(c.name);
  std::string s;
  for (std::size_t n = 0; n < names.size(); ++n) {
    if (n > 0) s += n + 1 == names.size() ? last_separator : separator;
    s += names[n];
  }
  return s;
}

std::string log_column_need(const MotorLogColumn& column) {
  switch (column.role) {
    case LogColumnRole::time: return "required";
    case LogColumnRole::voltage: return "required, unless `--duty-column`";
    case LogColumnRole::current: return "optional";
    case LogColumnRole::counts:
    case LogColumnRole::angle: break;
  }
  std::size_t choice = 0, choices = 0;
  for (const MotorLogColumn& c : kLogColumns)
    if (is_angle_source(c.role)) {
      ++choices;
      if (c.name == column.name) choice = choices;
    }
  return "the angle, choice " + std::to_string(choice) + " of " + std::to_string(choices);
}

std::string log_column_doc_row(const MotorLogColumn& column) {
  return "| `" + name_of(column) + "` | " + std::string(column.unit) + " | " + log_column_need(column) + " | " +
         std::string(column.meaning) + " |";
}

MotorLog parse_motor_log(std::istream& in, const std::string& source, const LogReadOptions& options) {
  std::string line;
  if (!std::getline(in, line)) throw LogError(source + ": row 1: empty file (expected a header row " + header_pattern() + ")");
  if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // a UTF-8 byte order mark, as the TOML loader accepts
  const std::vector<std::string> header = split_csv_line(line);
  auto find = [&](std::string_view name) -> int {
    for (std::size_t n = 0; n < header.size(); ++n)
      if (header[n] == name) return int(n);
    return -1;
  };
  // The angle: the first angle source of kLogColumns present (encoder_counts, else angle_rad, else theta_meas_rad).
  const bool duty = !options.duty_column.empty();
  const int ct = find(kTime.name), cv = duty ? find(options.duty_column) : find(kVoltage.name),
            ci = find(kCurrent.name);
  const MotorLogColumn* angle_source = nullptr;
  for (const MotorLogColumn& c : kLogColumns)
    if (!angle_source && is_angle_source(c.role) && find(c.name) >= 0) angle_source = &c;
  if (ct < 0) throw LogError(where(source, 1, name_of(kTime)) + "missing column (" + header_rule() + ")");
  if (cv < 0 && duty) throw LogError(where(source, 1, options.duty_column) + "missing column (the duty column given by --duty-column)");
  if (cv < 0) throw LogError(where(source, 1, name_of(kVoltage)) + "missing column (" + header_rule() + ")");
  if (duty && !(options.supply_voltage_v > 0.0 && std::isfinite(options.supply_voltage_v)))
    throw LogError(source + ": a duty column needs the supply voltage (--supply-voltage-v, allowed: > 0)");
  if (duty && !(options.duty_full_scale > 0.0 && std::isfinite(options.duty_full_scale)))
    throw LogError(source + ": the duty's full scale must be > 0 (--duty-full-scale)");
  const double volts_per_duty = duty ? options.supply_voltage_v / options.duty_full_scale : 1.0;
  if (!angle_source)
    throw LogError(where(source, 1, name_of(kCounts)) + "missing column: none of " + log_angle_sources(", ", ", "));
  if (options.counts_per_rev < 1) throw LogError(source + ": counts_per_rev must be ≥ 1");
  const bool counts = angle_source->role == LogColumnRole::counts;
  const int cangle = find(angle_source->name);
  // A radian angle beside the counts (as `dcservo rt` writes them) must agree with them.
  const int ca = counts ? find(kAngle.name) : -1;
  const bool both = ca >= 0;
  const double count_rad = 2.0 * std::numbers::pi / options.counts_per_rev;

  MotorLog log;
  if (counts) log.counts_per_rev = options.counts_per_rev;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = split_csv_line(line);
    auto number = [&](int column) {
      const std::string name = header[std::size_t(column)];
      if (std::size_t(column) >= cells.size() || cells[std::size_t(column)].empty())
        throw LogError(where(source, row, name) + "empty cell");
      const std::string& text = cells[std::size_t(column)];
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size() || errno == ERANGE)
        throw LogError(where(source, row, name) + "not a number: '" + text + "'");
      if (!std::isfinite(x)) throw LogError(where(source, row, name) + "not finite: '" + text + "'");
      if (counts && column == cangle && x != std::floor(x))
        throw LogError(where(source, row, name) + "encoder counts must be integers: '" + text + "'");
      if (counts && column == cangle && std::abs(x) > kMaxExactCount)
        throw LogError(where(source, row, name) + "encoder count '" + text +
                       "' beyond 2^53 (allowed: |counts| ≤ 9007199254740992, where every integer is exact)");
      return x;
    };
    log.time_s.push_back(number(ct));
    log.voltage_v.push_back(duty ? number(cv) * volts_per_duty : number(cv));
    const double a = number(cangle);
    log.angle_rad.push_back(counts ? (a + 0.5) * count_rad : a);
    if (counts && both) {  // the two columns must tell the same angle: θ in [n·Δ, (n+1)·Δ), within a count
      const double theta = number(ca);
      if (!(std::abs(theta - log.angle_rad.back()) <= count_rad * (1.0 + 1e-9) + 1e-12 * std::abs(theta)))
        throw LogError(where(source, row, name_of(kAngle)) + "contradicts " + name_of(kCounts) + ": " + general(theta, 10) +
                       " rad, while " + text_of_count(a) + " counts are " + general(a * count_rad, 10) + " … " +
                       general((a + 1.0) * count_rad, 10) + " rad at " + std::to_string(options.counts_per_rev) +
                       " counts per revolution (allowed: within one count; give one of the two columns)");
    }
    if (ci >= 0) log.current_a.push_back(number(ci));
  }
  validate_motor_log(log, source, options.voltage_limit_v);
  measure_time_steps(log);
  return log;
}

MotorLog read_motor_log(const std::filesystem::path& path, const LogReadOptions& options) {
  std::string text;
  try {
    text = read_input_file(path, kLogInput);  // bounded, regular files only (input_file.hpp)
  } catch (const ConfigError& e) {
    throw LogError(e.what());
  }
  std::istringstream in(std::move(text));
  return parse_motor_log(in, path.string(), options);
}


void validate_motor_log(const MotorLog& log, const std::string& source, double voltage_limit_v) {
  const std::size_t n = log.size();
  if (log.voltage_v.size() != n || log.angle_rad.size() != n || (!log.current_a.empty() && log.current_a.size() != n))
    throw LogError(source + ": columns of different lengths");
  if (n < kMinLogRows)
    throw LogError(source + ": " + std::to_string(n) + " data rows; identification needs at least " +
                   std::to_string(kMinLogRows));
  for (std::size_t k = 0; k < n; ++k) {
    auto check = [&](double x, const MotorLogColumn& column) {
      if (!std::isfinite(x)) throw LogError(where(source, k + 2, name_of(column)) + "not finite");
    };
    check(log.time_s[k], kTime);
    check(log.voltage_v[k], kVoltage);
    check(log.angle_rad[k], log.counts_per_rev ? kCounts : kAngle);
    if (!log.current_a.empty()) check(log.current_a[k], kCurrent);
  }
  const double ts = (log.time_s[n - 1] - log.time_s[0]) / double(n - 1);
  if (!(ts > 0.0)) throw LogError(where(source, 3, name_of(kTime)) + "time does not increase");
  std::vector<double> steps(n - 1);
  for (std::size_t k = 1; k < n; ++k) {
    const double dt = log.time_s[k] - log.time_s[k - 1];
    if (!(dt > 0.0))
      throw LogError(where(source, k + 2, name_of(kTime)) + "time not increasing (" + general(log.time_s[k], 10) +
                     " after " + general(log.time_s[k - 1], 10) + ")");
    steps[k - 1] = dt;
  }
  std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  for (std::size_t k = 1; k < n; ++k) {
    const double dt = log.time_s[k] - log.time_s[k - 1];
    if (dt > 5.0 * median)
      throw LogError(where(source, k + 2, name_of(kTime)) + "gap of " + general(dt) + " s after t = " +
                     general(log.time_s[k - 1], 10) + " s (the median step is " + general(median) +
                     " s; allowed: at most 5× the median step)");
  }
  const auto [vmin, vmax] = std::minmax_element(log.voltage_v.begin(), log.voltage_v.end());
  if (*vmin == *vmax)
    throw LogError(source + ": column '" + name_of(kVoltage) + "': the voltage never changes (" + general(*vmin) +
                   " V in every row); nothing to identify");
  const bool all_saturated = std::all_of(log.voltage_v.begin(), log.voltage_v.end(),
                                         [&](double v) { return std::abs(v) >= voltage_limit_v * (1.0 - 1e-9); });
  if (all_saturated)
    throw LogError(source + ": column '" + name_of(kVoltage) + "': every sample is saturated (|v| ≥ " + general(voltage_limit_v) +
                   " V); the log holds no unsaturated data");
}

void measure_time_steps(MotorLog& log) {
  const std::size_t n = log.size();
  if (n < 2) return;
  std::vector<double> steps(n - 1);
  for (std::size_t k = 1; k < n; ++k) steps[k - 1] = log.time_s[k] - log.time_s[k - 1];
  const double mean = (log.time_s[n - 1] - log.time_s[0]) / double(n - 1);
  const auto [lo, hi] = std::minmax_element(steps.begin(), steps.end());
  log.step_min_s = *lo;
  log.step_max_s = *hi;
  log.even = true;
  for (std::size_t k = 0; k + 1 < n; ++k)
    log.even = log.even && std::abs(steps[k] - mean) <= 1e-3 * mean + 1e-12 * std::abs(log.time_s[k + 1]);
  std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
  log.step_median_s = steps[steps.size() / 2];
  log.sample_time_s = mean;
}

void write_motor_log(std::ostream& out, const MotorLog& log) {
  const bool counts = log.counts_per_rev.has_value();
  const bool current = !log.current_a.empty();
  out << kTime.name << ',' << kVoltage.name << ',' << (counts ? kCounts.name : kAngle.name);
  if (current) out << ',' << kCurrent.name;
  out << '\n';
  const double count_rad = counts ? 2.0 * std::numbers::pi / *log.counts_per_rev : 1.0;
  out << std::setprecision(17);
  for (std::size_t k = 0; k < log.size(); ++k) {
    out << log.time_s[k] << ',' << log.voltage_v[k] << ',';
    if (counts)
      out << static_cast<long long>(std::floor(log.angle_rad[k] / count_rad + 1e-6));
    else
      out << log.angle_rad[k];
    if (current) out << ',' << log.current_a[k];
    out << '\n';
  }
}

}  // namespace dcservo::io
