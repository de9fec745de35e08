// dcservo/sweep/sweep.hpp — Monte Carlo sweeps over scenario keys (docs/model.md §13).
//
// A sweep file names a base scenario, a number of runs, a seed and the keys
// to vary ([[vary]]: key by its full name, distribution uniform | normal |
// lognormal | grid, absolute or relative to the base value). Run i draws
// every key from generators seeded by (seed, i, key index), edits the parsed
// base scenario and loads it through the normal loader, so a run depends on
// (sweep file, base scenario, i) only: never on jobs, shards or the order in
// which runs complete. Rows of runs.csv: `run`, `controller`, every varied
// key, every figure of docs/model.md §9 (sweep_figure_names()), `diverged`.
//
// Key names: `duration_s`; `plant.resistance_ohm`; `sensor.noise_std_rad`;
// `reference.amplitude_rad`; `plant.schedule.<i>.at_s`, `sensor.fault.<i>.at_s`,
// `reference.add.<i>.frequency_hz` (i: 0-based position in the file);
// `controller.<name or i>.kp`, `controller.<name or i>.estimator.b_min`;
// a pair element as `controller.lqr.q[0]`. Integer keys take rounded draws.
//
// Errors (ConfigError, exit status 2 at the CLI): message with the sweep
// file's name and line, or, for a base scenario that fails to load, the
// scenario's own file:line message prefixed by the sweep file's.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/figures.hpp"
#include "dcservo/os/output_folder.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

namespace dcservo::io {

enum class SweepDistribution { uniform, normal, lognormal, grid };

/// One [[vary]] entry, resolved to absolute parameters.
struct SweepKey {
  std::string key;  // the full name, as in the sweep file and the runs.csv header
  SweepDistribution distribution = SweepDistribution::uniform;
  bool relative = false;   // parameters were given relative to base_value
  bool integer = false;    // an integer key: draws are rounded to the nearest integer
  double base_value = 0;   // the base scenario's value (or the schema default)
  double low = 0, high = 0;          // uniform
  double mean = 0, std_dev = 0;      // normal
  double median = 0, sigma = 0;      // lognormal: median·exp(sigma·z)
  std::vector<double> values;        // grid
  int line = 0;                      // of the [[vary]] table in the sweep file
};

/// shard `index` of `count`: the runs i with i mod count = index.
struct SweepShard {
  std::uint64_t index = 0, count = 1;
};

struct SweepTables;  // the parsed base scenario and the key paths (toml++, private)

struct Sweep {
  std::string source;            // sweep file name, for messages and summary.json
  std::string scenario_source;   // the base scenario's path as resolved
  std::string hash;              // "fnv1a64:<16 hex digits>" of the sweep and base scenario texts
  std::uint64_t runs = 0;
  std::uint64_t seed = 1;
  std::vector<SweepKey> vary;
  Scenario base;                 // the base scenario as loaded
  std::shared_ptr<const SweepTables> tables;
};

inline constexpr std::uint64_t kMaxSweepRuns = 1'000'000'000;

/// Loads a sweep file and its base scenario (path relative to the sweep file). Throws ConfigError.
[[nodiscard]] Sweep load_sweep_file(const std::string& path);
/// Same from texts (the sweep file's `scenario` key then only names the base in messages).
[[nodiscard]] Sweep load_sweep_string(std::string_view sweep_text, const std::string& sweep_source,
                                      std::string_view scenario_text, const std::string& scenario_source);

/// The values run i takes for every varied key (sweep.vary order).
[[nodiscard]] std::vector<double> sweep_draw(const Sweep& sweep, std::uint64_t run);
/// The scenario of run i, loaded and validated. Throws ConfigError naming the run and its values.
[[nodiscard]] Scenario sweep_scenario(const Sweep& sweep, std::uint64_t run);
/// The scenario of run i as TOML text (what `--run i` writes; loads to sweep_scenario(run)).
[[nodiscard]] std::string sweep_scenario_toml(const Sweep& sweep, std::uint64_t run);

/// Figure columns of runs.csv, in order (the names of figures.hpp's list, the keys of figures_json).
[[nodiscard]] std::span<const std::string_view> sweep_figure_names() noexcept;
/// Appends the figure cells of a runs.csv row, each after a ',': a count as an
/// integer, a number in its shortest exact text, an estimate empty without an estimator.
void append_figure_cells(std::string& row, const Figures& f);
/// The header line of runs.csv (with '\n').
[[nodiscard]] std::string sweep_csv_header(const Sweep& sweep);
/// The rows of run i (one per controller, each ending in '\n'); `diverged` counts flagged rows.
/// `base_table` (`reference_table<double>(sweep.base)`, simulation.hpp) is
/// used when run i's reference, sample time and duration are the base's;
/// otherwise, or when it is empty, the run tabulates its own.
[[nodiscard]] std::string sweep_run_rows(const Sweep& sweep, std::uint64_t run, std::size_t* diverged = nullptr,
                                         ReferenceTable<double> base_table = {});

struct SweepProgress {
  std::uint64_t done = 0, total = 0;
};

/// Runs the shard's runs on `jobs` threads (0: every core), streaming their
/// rows to `out` in run order, in blocks (memory bounded by the block, never
/// the sweep). `progress` is called after each block. Returns the number of
/// diverged rows.
std::uint64_t run_sweep(const Sweep& sweep, SweepShard shard, unsigned jobs, std::ostream& out,
                        const std::function<void(const SweepProgress&)>& progress = {});

/// summary.json's "sweep" object: file, scenario, hash, runs, seed, vary keys, controllers, shard, integrator.
[[nodiscard]] nlohmann::json sweep_metadata(const Sweep& sweep, SweepShard shard);
/// summary.json of a runs.csv: {"dcservo_version", "sweep": metadata, "rows", "rows_digest", "controllers": [{name, type,
/// rows, diverged, figures: {figure: {mean, std, min, p5, p50, p95, max, worst_run}}}]}. Reads the file
/// as many times as memory needs (columns in groups), never all of it at once.
[[nodiscard]] nlohmann::json sweep_summary(const nlohmann::json& metadata, const std::string& runs_csv_path);

/// Called with the staged output folder and the summary before a merged sweep is committed
/// (e.g. to draw its figures into the same folder).
using BeforeCommit = std::function<void(OutputDirectory&, const nlohmann::json& summary)>;

/// "fnv1a64:<16 hex digits>" of a runs.csv's bytes (header and rows): summary.json's "rows_digest".
[[nodiscard]] std::string rows_digest(const std::string& runs_csv_path);

/// Joins shard directories (runs.csv + summary.json each) into `out_dir`: rows in run order and the
/// summary of the whole. Throws ConfigError (naming the file and key) for a summary.json whose sweep
/// metadata is missing, of the wrong JSON type or out of range (shard count 0, index ≥ count), for
/// shards of different sweeps, a missing or repeated shard, and a runs.csv whose bytes do not match
/// the shard's rows_digest (an edited row). `force`: as OutputOptions::force. `out_dir` may not hold a shard.
void merge_sweep_shards(std::span<const std::string> shard_dirs, const std::string& out_dir,
                        const BeforeCommit& before_commit = {}, bool force = false);

}  // namespace dcservo::io
