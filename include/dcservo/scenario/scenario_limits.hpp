// dcservo/scenario/scenario_limits.hpp — load-time checks that keep a run bounded
// and meaningful (docs/scenario.md, "Limits"). Every check throws ConfigError
// (exit status 2) naming the numbers and what would be allowed.
//
// - the scenario file: a regular file of at most kMaxScenarioFileBytes;
// - controller names map one-to-one to CSV files: no two names with the same
//   file name (compared case-insensitively, for case-insensitive file
//   systems), and "<file name>.csv" within kMaxFileNameBytes;
// - run size: 1 ≤ round(duration_s/sample_time_s) and samples × controllers
//   ≤ max_samples() (default kDefaultMaxSamples, `--max-samples`);
// - every plant parameter set (initial and after each schedule entry) passes
//   check() (parameter_fields.hpp: each member's range from its field list,
//   J and the derived A, B of Eq. 4 from relations() in motor_parameters.hpp);
// - schedule entries strictly before duration_s;
// - stability of the discretised plant: with RK4 every eigenvalue of the
//   one-substep transition matrix R(hA) (A the ω–i block, b + τ_c/ω_ε for the
//   friction slope, h = Ts/substeps) has modulus ≤ 1; with exact ZOH the
//   coefficients are finite. The message gives the substep count that works.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "dcservo/scenario/scenario.hpp"

namespace dcservo::io {

inline constexpr std::uintmax_t kMaxScenarioFileBytes = 16u << 20;  // 16 MiB
inline constexpr std::size_t kMaxFileNameBytes = 255;               // NAME_MAX on Linux and macOS
// Series are streamed to disk by the CLI (csv_series.hpp), so this bounds the
// CSVs (≈ 300 B per sample: 6 GB) and Python's in-memory results (≈ 420 B per sample).
inline constexpr std::uint64_t kDefaultMaxSamples = 20'000'000;

/// The process-wide bound on samples × controllers of one run (set by `--max-samples`).
[[nodiscard]] std::uint64_t max_samples() noexcept;
void set_max_samples(std::uint64_t n) noexcept;

/// Refuses paths that are not regular files or are too large (before reading; input_file.hpp).
void check_scenario_file(const std::string& path);

/// Refuses what check_scenario_limits lists for a loaded scenario (called by validate()).
void check_scenario_limits(const Scenario& s);

/// Controller names seen so far, by their CSV file name; add() returns the
/// problem text for a name that collides with an earlier one or is too long.
class ControllerFileNames {
 public:
  [[nodiscard]] std::optional<std::string> add(const std::string& name, int line);

 private:
  std::map<std::string, std::pair<std::string, int>> seen_;  // folded file name -> (name, line)
};

}  // namespace dcservo::io
