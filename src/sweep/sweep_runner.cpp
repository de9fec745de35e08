// Sweeps (docs/model.md §13): runs.csv rows, the threaded runner, the
// statistics of summary.json (from runs.csv, so a whole sweep and a merge of
// its shards give the same file), and the merge of shards.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/parallel_for.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/sweep/sweep.hpp"

namespace dcservo::io {

namespace {

constexpr auto kFigureNames = [] {
  std::array<std::string_view, kFigureCount> a{};
  std::size_t n = 0;
  for_each_figure([&](const auto& c) { a[n++] = c.name; });
  return a;
}();

void append_number(std::string& s, double x) {
  if (std::isnan(x)) { s += "nan"; return; }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back to x
  s.append(buf, r.ptr);
}
void append_integer(std::string& s, std::uint64_t x) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}
void append_field(std::string& s, std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) { s += text; return; }
  s += '"';
  for (char c : text) {
    if (c == '"') s += '"';
    s += c;
  }
  s += '"';
}

/// Splits one CSV line (RFC 4180 quoting) into fields, as views: into `line` for an unquoted field,
/// else into `unquoted`, which holds the unquoted text of the quoted fields (reused across lines).
void split_csv(std::string_view line, std::vector<std::string_view>& fields, std::string& unquoted) {
  fields.clear();
  if (line.find('"') == std::string_view::npos) {  // the common line: views into it, no copy
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string_view::npos; start = comma + 1)
      fields.push_back(line.substr(start, comma - start));
    fields.push_back(line.substr(start));
    return;
  }
  unquoted.clear();
  unquoted.reserve(line.size());  // no reallocation below: the views stay valid
  std::size_t begin = 0;
  bool quoted = false;
  for (std::size_t n = 0; n < line.size(); ++n) {
    const char c = line[n];
    if (quoted) {
      if (c == '"' && n + 1 < line.size() && line[n + 1] == '"') { unquoted += '"'; ++n; }
      else if (c == '"') quoted = false;
      else unquoted += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::string_view(unquoted).substr(begin));
      begin = unquoted.size();
    } else {
      unquoted += c;
    }
  }
  fields.push_back(std::string_view(unquoted).substr(begin));
}
void split_csv(std::string_view line, std::vector<std::string>& fields) {
  std::vector<std::string_view> views;
  std::string unquoted;
  split_csv(line, views, unquoted);
  fields.assign(views.begin(), views.end());
}

bool diverged(const Figures& f) {
  return !std::isfinite(f.rms_error_deg) || !std::isfinite(f.max_abs_error_deg) || !std::isfinite(f.energy_paper_j) ||
         !std::isfinite(f.energy_electrical_j);
}

std::uint64_t shard_size(std::uint64_t runs, SweepShard s) {
  return s.index >= runs ? 0 : (runs - 1 - s.index) / s.count + 1;
}

}  // namespace

std::span<const std::string_view> sweep_figure_names() noexcept { return kFigureNames; }

void append_figure_cells(std::string& s, const Figures& f) {
  for_each_figure([&](const auto& c) {
    s += ',';
    if constexpr (std::is_same_v<std::decay_t<decltype(f.*c.member)>, std::uint64_t>) append_integer(s, f.*c.member);
    else if (!c.needs_estimator() || f.has_estimates) append_number(s, f.*c.member);
  });
}

std::string sweep_csv_header(const Sweep& sw) {
  std::string s = "run,controller";
  for (const auto& k : sw.vary) {
    s += ',';
    append_field(s, k.key);
  }
  for (auto name : kFigureNames) {
    s += ',';
    s += name;
  }
  return s + ",diverged\n";
}

std::string sweep_run_rows(const Sweep& sw, std::uint64_t run, std::size_t* diverged_rows,
                           ReferenceTable<double> base_table) {
  const std::vector<double> values = sweep_draw(sw, run);
  const Scenario sc = sweep_scenario(sw, run);
  std::string s;
  std::size_t flagged = 0;
  const bool shared = !base_table.empty() && sc.reference == sw.base.reference &&
                      sc.sample_time_s == sw.base.sample_time_s && sc.duration_s == sw.base.duration_s;
  const std::vector<ReferenceSample<double>> own = shared ? std::vector<ReferenceSample<double>>{} : reference_table<double>(sc);
  const ReferenceTable<double> table = shared ? base_table : ReferenceTable<double>(own);
  for (std::size_t n = 0; n < sc.controllers.size(); ++n) {
    const Figures f = run_controller<double>(sc, n, false, [] { throw_if_interrupted(); }, table).figures;
    append_integer(s, run);
    s += ',';
    append_field(s, sc.controllers[n].name);
    for (std::size_t k = 0; k < values.size(); ++k) {
      s += ',';
      append_number(s, values[k]);
    }
    append_figure_cells(s, f);
    const bool d = diverged(f);
    flagged += d ? 1 : 0;
    s += d ? ",1\n" : ",0\n";
  }
  if (diverged_rows) *diverged_rows = flagged;
  return s;
}

std::uint64_t run_sweep(const Sweep& sw, SweepShard shard, unsigned jobs, std::ostream& out,
                        const std::function<void(const SweepProgress&)>& progress) {
  check_jobs(jobs, "--jobs");
  const std::uint64_t total = shard_size(sw.runs, shard);
  const std::size_t threads = resolve_jobs(jobs);
  const std::uint64_t block = std::max<std::uint64_t>(64, 256 * threads);
  std::vector<std::string> rows;
  std::vector<std::size_t> flagged;
  const std::vector<ReferenceSample<double>> base_table = reference_table<double>(sw.base);
  std::uint64_t diverged_rows = 0;
  for (std::uint64_t start = 0; start < total; start += block) {
    throw_if_interrupted();
    const std::size_t b = std::size_t(std::min(block, total - start));
    rows.assign(b, {});
    flagged.assign(b, 0);
    parallel_for(b, jobs, [&](std::size_t j) {
      rows[j] = sweep_run_rows(sw, shard.index + (start + j) * shard.count, &flagged[j], base_table);
    });
    for (std::size_t j = 0; j < b; ++j) {
      out << rows[j];
      diverged_rows += flagged[j];
    }
    if (!out) throw std::runtime_error("cannot write runs.csv");
    if (progress) progress({start + b, total});
  }
  return diverged_rows;
}

nlohmann::json sweep_metadata(const Sweep& sw, SweepShard shard) {
  nlohmann::json j;
  j["file"] = utf8_text(sw.source);
  j["scenario"] = utf8_text(sw.scenario_source);
  j["hash"] = sw.hash;
  j["runs"] = sw.runs;
  j["seed"] = sw.seed;
  j["vary"] = nlohmann::json::array();
  for (const auto& k : sw.vary) j["vary"].push_back(k.key);
  j["controllers"] = nlohmann::json::array();
  for (const auto& c : sw.base.controllers)
    j["controllers"].push_back({{"name", c.name}, {"type", std::string(to_string(c.type()))}});
  j["integrator"] = integrator_ran(sw.base);
  j["shard"] = shard.count > 1 ? nlohmann::json{{"index", shard.index}, {"count", shard.count}} : nlohmann::json(nullptr);
  return j;
}

namespace {

/// The statistics of one (controller, figure) column.
struct ColumnStats {
  std::uint64_t n = 0;
  double sum = 0, min = std::numeric_limits<double>::infinity(), max = -std::numeric_limits<double>::infinity();
  std::uint64_t worst_run = 0;
  double sum_sq_dev = 0;
  // Order statistics for p5, p50, p95 (linear interpolation, ranks h = (n−1)q): target ranks and values.
  struct Target {
    std::uint64_t rank = 0;
    double lo = 0, hi = 0;        // values of rank `rank` lie in [lo, hi]
    std::uint64_t below = 0;      // values < lo
    bool collect = false, done = false;
    double value = 0;
    std::vector<std::uint64_t> bins;
    std::vector<double> bin_min, bin_max;
    std::vector<double> collected;
  };
  std::vector<Target> targets;
};

constexpr std::size_t kBins = 4096;
constexpr std::size_t kCollectMax = 1 << 16;
constexpr double kQuantiles[] = {0.05, 0.50, 0.95};

struct RunsFile {
  std::vector<std::string> header;
  std::size_t figure_begin = 0;  // index of the first figure column
  std::vector<std::size_t> figure_columns;  // header positions of kFigureNames
};

RunsFile read_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line)) throw ConfigError(path, 0, 0, "", "cannot read runs.csv");
  RunsFile f;
  split_csv(line, f.header);
  for (auto name : kFigureNames) {
    const auto it = std::find(f.header.begin(), f.header.end(), name);
    if (it == f.header.end()) throw ConfigError(path, 1, 0, "", "no column '" + std::string(name) + "' in runs.csv");
    f.figure_columns.push_back(std::size_t(it - f.header.begin()));
  }
  if (f.header.size() < 2 || f.header[0] != "run" || f.header[1] != "controller")
    throw ConfigError(path, 1, 0, "", "runs.csv must start with the columns run,controller");
  return f;
}

/// Calls row(controller index, run, fields) for every data row.
template <typename Row>
void for_each_row(const std::string& path, const std::map<std::string, std::size_t, std::less<>>& controllers, Row&& row) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  std::vector<std::string_view> fields;
  std::string unquoted;
  std::uint64_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    split_csv(line, fields, unquoted);
    const auto it = controllers.find(fields.size() > 1 ? fields[1] : std::string_view());
    std::uint64_t run = 0;
    const auto r = std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), run);
    if (it == controllers.end() || r.ec != std::errc())
      throw ConfigError(path, int(std::min<std::uint64_t>(line_no, std::numeric_limits<int>::max())), 0, "",
                        "not a row of this sweep");
    row(it->second, run, fields);
  }
}

bool parse_value(std::string_view text, double& x) {
  if (text.empty()) return false;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
  return r.ec == std::errc() && std::isfinite(x);
}

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

/// runs.csv read against the sweep's controllers: the file's columns, the row of each controller name.
struct RunsTable {
  RunsFile file;
  std::string path;
  std::map<std::string, std::size_t, std::less<>> index;  // controller name → position in the metadata
  std::size_t controllers = 0;
};

/// Every (controller, figure) column's statistics, controller-major ([c · nf + j]), and the row counts.
struct SweepTally {
  std::vector<ColumnStats> stats;
  std::vector<std::uint64_t> rows, diverged_rows;
};

/// Pass 1: counts, sums, extremes and the worst (largest) run of every column.
SweepTally count_pass(const RunsTable& t) {
  const std::size_t nf = kFigureNames.size();
  SweepTally out{std::vector<ColumnStats>(t.controllers * nf), std::vector<std::uint64_t>(t.controllers, 0),
                 std::vector<std::uint64_t>(t.controllers, 0)};
  const std::size_t diverged_col = t.file.header.size() - 1;
  double x = 0;
  for_each_row(t.path, t.index, [&](std::size_t c, std::uint64_t run, const std::vector<std::string_view>& f) {
    ++out.rows[c];
    if (diverged_col < f.size() && f[diverged_col] == "1") ++out.diverged_rows[c];
    for (std::size_t j = 0; j < nf; ++j) {
      if (t.file.figure_columns[j] >= f.size() || !parse_value(f[t.file.figure_columns[j]], x)) continue;
      ColumnStats& s = out.stats[c * nf + j];
      ++s.n;
      s.sum += x;
      s.min = std::min(s.min, x);
      if (x > s.max) { s.max = x; s.worst_run = run; }
    }
  });
  return out;
}

/// The two ranks each quantile of kQuantiles interpolates between, as targets within [min, max]; a column
/// of at most kCollectMax values collects them in the next pass, a longer one narrows by histograms first.
void add_quantile_targets(ColumnStats& s) {
  if (s.n == 0) return;
  for (double q : kQuantiles) {
    const double h = double(s.n - 1) * q;
    const auto r0 = std::uint64_t(std::floor(h));
    for (std::uint64_t r : {r0, std::min(r0 + 1, s.n - 1)}) {
      ColumnStats::Target t;
      t.rank = r;
      t.lo = s.min;
      t.hi = s.max;
      if (s.min == s.max) { t.done = true; t.value = s.min; }
      else if (s.n <= kCollectMax) t.collect = true;  // few values: collected at once, no histogram pass
      s.targets.push_back(std::move(t));
    }
  }
}

/// Readies every open target for a pass (an empty collection or empty histograms); false when none is open.
bool prepare_targets(std::vector<ColumnStats>& stats) {
  bool open = false;
  for (auto& s : stats)
    for (auto& t : s.targets)
      if (!t.done) {
        open = true;
        if (t.collect) t.collected.clear();
        else { t.bins.assign(kBins, 0); t.bin_min.assign(kBins, std::numeric_limits<double>::infinity()); t.bin_max.assign(kBins, -std::numeric_limits<double>::infinity()); }
      }
  return open;
}

/// One reading of the file: on the first, the sum of squared deviations; each value inside an open
/// target's interval goes into its histogram or its collection.
void scan_pass(const RunsTable& table, std::vector<ColumnStats>& stats, bool first) {
  const std::size_t nf = kFigureNames.size();
  double x = 0;
  for_each_row(table.path, table.index, [&](std::size_t c, std::uint64_t, const std::vector<std::string_view>& f) {
    for (std::size_t j = 0; j < nf; ++j) {
      ColumnStats& s = stats[c * nf + j];
      if (s.n == 0 || table.file.figure_columns[j] >= f.size() || !parse_value(f[table.file.figure_columns[j]], x)) continue;
      if (first) {
        const double d = x - s.sum / double(s.n);
        s.sum_sq_dev += d * d;
      }
      for (auto& t : s.targets) {
        if (t.done || x < t.lo || x > t.hi) continue;
        if (t.collect) { t.collected.push_back(x); continue; }
        const double width = t.hi - t.lo;
        auto b = std::size_t((x - t.lo) / width * double(kBins));
        if (b >= kBins) b = kBins - 1;
        ++t.bins[b];
        t.bin_min[b] = std::min(t.bin_min[b], x);
        t.bin_max[b] = std::max(t.bin_max[b], x);
      }
    }
  });
}

/// After a pass: a collected target selects its value; a histogram target narrows to the bin holding its rank
/// (done when the bin holds one value, collected next when it holds few).
void narrow_targets(std::vector<ColumnStats>& stats) {
  for (auto& s : stats)
    for (auto& t : s.targets) {
      if (t.done) continue;
      if (t.collect) {
        const std::size_t k = std::size_t(t.rank - t.below);
        std::nth_element(t.collected.begin(), t.collected.begin() + std::ptrdiff_t(k), t.collected.end());
        t.value = t.collected[k];
        t.done = true;
        t.collected = {};
        continue;
      }
      std::uint64_t cum = t.below;
      for (std::size_t b = 0; b < kBins; ++b) {
        if (t.rank < cum + t.bins[b]) {
          t.below = cum;
          t.lo = t.bin_min[b];
          t.hi = t.bin_max[b];
          if (t.lo == t.hi) { t.done = true; t.value = t.lo; }
          else if (t.bins[b] <= kCollectMax) t.collect = true;
          break;
        }
        cum += t.bins[b];
      }
      t.bins = {}; t.bin_min = {}; t.bin_max = {};
    }
}

/// One figure's count, mean, std, min, p5, p50, p95, max and worst run (nulls without values).
nlohmann::json figure_json(const ColumnStats& s) {
  nlohmann::json fj;
  fj["count"] = s.n;
  if (s.n == 0) {
    for (const char* k : {"mean", "std", "min", "p5", "p50", "p95", "max", "worst_run"}) fj[k] = nullptr;
    return fj;
  }
  fj["mean"] = number_or_null(s.sum / double(s.n));
  fj["std"] = number_or_null(s.n > 1 ? std::sqrt(s.sum_sq_dev / double(s.n - 1)) : 0.0);
  fj["min"] = s.min;
  const char* names[] = {"p5", "p50", "p95"};
  const double qs[] = {0.05, 0.50, 0.95};
  for (int q = 0; q < 3; ++q) {
    const auto& lo = s.targets[std::size_t(2 * q)];
    const auto& hi = s.targets[std::size_t(2 * q + 1)];
    const double h = double(s.n - 1) * qs[q];
    const double frac = h - std::floor(h);
    fj[names[q]] = number_or_null(lo.value + frac * (hi.value - lo.value));
  }
  fj["max"] = s.max;
  fj["worst_run"] = s.worst_run;
  return fj;
}

}  // namespace

nlohmann::json sweep_summary(const nlohmann::json& metadata, const std::string& runs_csv_path) {
  RunsTable table{read_header(runs_csv_path), runs_csv_path, {}, 0};
  const auto& list = metadata.at("controllers");
  for (std::size_t n = 0; n < list.size(); ++n) table.index[list[n].at("name").get<std::string>()] = n;
  table.controllers = list.size();
  const std::size_t nf = kFigureNames.size();

  SweepTally tally = count_pass(table);
  for (auto& s : tally.stats) add_quantile_targets(s);
  // Passes 2…: the sum of squared deviations, then refine each rank's interval by histograms until few values
  // remain in it, collect those, and select. Each pass reads the file once; memory stays per column, not per row.
  for (int pass = 0; pass < 64; ++pass) {
    const bool first = pass == 0;
    if (!prepare_targets(tally.stats) && !first) break;
    scan_pass(table, tally.stats, first);
    narrow_targets(tally.stats);
  }

  nlohmann::json out;
  out["dcservo_version"] = DCSERVO_VERSION;
  out["sweep"] = metadata;
  std::uint64_t all_rows = 0;
  for (auto r : tally.rows) all_rows += r;
  out["rows"] = all_rows;
  out["rows_digest"] = rows_digest(runs_csv_path);  // checked by merge (docs/sweeps.md)
  out["controllers"] = nlohmann::json::array();
  for (std::size_t c = 0; c < table.controllers; ++c) {
    nlohmann::json cj;
    cj["name"] = list[c].at("name");
    cj["type"] = list[c].at("type");
    cj["rows"] = tally.rows[c];
    cj["diverged"] = tally.diverged_rows[c];
    nlohmann::json figs = nlohmann::json::object();
    for (std::size_t j = 0; j < nf; ++j) figs[std::string(kFigureNames[j])] = figure_json(tally.stats[c * nf + j]);
    cj["figures"] = figs;
    out["controllers"].push_back(cj);
  }
  return out;
}

std::string rows_digest(const std::string& runs_csv_path) {
  std::ifstream in(runs_csv_path, std::ios::binary);
  if (!in) throw ConfigError(runs_csv_path, 0, 0, "", "cannot read runs.csv");
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const auto n = std::size_t(in.gcount());
    for (std::size_t k = 0; k < n; ++k) {
      h ^= static_cast<unsigned char>(buf[k]);
      h *= 0x100000001b3ULL;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return "fnv1a64:" + std::string(text);
}

namespace {

/// A shard's summary.json, checked key by key: every refusal names the file and the key (exit status 2).
struct ShardMeta {
  nlohmann::json sweep;  // the "sweep" object
  std::uint64_t index = 0, count = 1, runs = 0;
  std::size_t controllers = 0;
  std::string hash, digest;
};

ShardMeta read_shard_summary(const std::filesystem::path& p, const std::string& dir) {
  const std::string shown = display_path(p);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_input_file(p, kSummaryInput));
  } catch (const ConfigError& e) {
    throw ConfigError(e.file(), 0, 0, "", e.problem() + " (is '" + safe_text(dir) + "' a sweep shard's output folder?)");
  } catch (const std::exception& e) {
    throw ConfigError(shown, 0, 0, "", std::string("not JSON: ") + e.what());
  }
  auto bad = [&](const std::string& key, const std::string& problem) { return ConfigError(shown, 0, 0, key, problem); };
  if (!j.is_object() || !j.contains("sweep") || !j["sweep"].is_object())
    throw bad("sweep", "not a sweep summary (no \"sweep\" object)");
  ShardMeta m;
  m.sweep = j["sweep"];
  const auto& sw = m.sweep;
  auto unsigned_at = [&](const nlohmann::json& obj, const char* key, const std::string& name, std::uint64_t lo,
                         std::uint64_t hi) {
    if (!obj.contains(key) || !obj[key].is_number_unsigned())
      throw bad(name, "missing or not a non-negative integer (allowed: an integer in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "])");
    const auto v = obj[key].get<std::uint64_t>();
    if (v < lo || v > hi)
      throw bad(name, "= " + std::to_string(v) + " out of range (allowed: [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "])");
    return v;
  };
  if (!sw.contains("hash") || !sw["hash"].is_string()) throw bad("sweep.hash", "missing or not a string");
  m.hash = sw["hash"].get<std::string>();
  m.runs = unsigned_at(sw, "runs", "sweep.runs", 1, kMaxSweepRuns);
  if (!sw.contains("controllers") || !sw["controllers"].is_array() || sw["controllers"].empty())
    throw bad("sweep.controllers", "missing, not an array, or empty");
  for (const auto& c : sw["controllers"])
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string() || !c.contains("type") || !c["type"].is_string())
      throw bad("sweep.controllers", "every entry must be an object with string \"name\" and \"type\"");
  m.controllers = sw["controllers"].size();
  if (!sw.contains("shard") || !(sw["shard"].is_null() || sw["shard"].is_object()))
    throw bad("sweep.shard", "missing, or neither null nor an object {index, count}");
  if (sw["shard"].is_object()) {
    m.count = unsigned_at(sw["shard"], "count", "sweep.shard.count", 1, kMaxSweepRuns);
    m.index = unsigned_at(sw["shard"], "index", "sweep.shard.index", 0, m.count - 1);
  }
  if (!j.contains("rows_digest") || !j["rows_digest"].is_string())
    throw bad("rows_digest", "missing or not a string (a shard written before dcservo wrote the digest of its "
                             "runs.csv: run the shard again)");
  m.digest = j["rows_digest"].get<std::string>();
  return m;
}

}  // namespace

void merge_sweep_shards(std::span<const std::string> dirs, const std::string& out_dir, const BeforeCommit& before_commit,
                        bool force) {
  namespace fs = std::filesystem;
  if (dirs.empty()) throw ConfigError("sweep merge", 0, 0, "", "no shard directories given");
  std::vector<ShardMeta> meta;
  for (const auto& d : dirs) meta.push_back(read_shard_summary(fs::path(d) / "summary.json", d));
  const std::string& hash = meta[0].hash;
  const std::uint64_t count = meta[0].count;
  nlohmann::json common = meta[0].sweep;
  common.erase("shard");
  if (count > dirs.size())
    throw ConfigError("sweep merge", 0, 0, "", "the shards are " + std::to_string(count) + " (" + safe_text(dirs[0]) +
                                                   "), but " + std::to_string(dirs.size()) + " folder(s) are given");
  std::vector<int> seen(count, -1);
  for (std::size_t n = 0; n < dirs.size(); ++n) {
    const auto& m = meta[n];
    if (m.hash != hash)
      throw ConfigError(safe_text(dirs[n]), 0, 0, "", "a shard of another sweep (" + safe_text(m.hash) + ", not " +
                                                         safe_text(hash) + " of " + safe_text(dirs[0]) + ")");
    nlohmann::json mine = m.sweep;
    mine.erase("shard");
    if (mine != common)
      throw ConfigError(safe_text(dirs[n]), 0, 0, "sweep", "summary.json's sweep differs from " + safe_text(dirs[0]) +
                                                              "'s beyond the shard (same hash, edited metadata)");
    if (m.count != count)
      throw ConfigError(safe_text(dirs[n]), 0, 0, "", "shard of " + std::to_string(m.count) + ", not of " +
                                                         std::to_string(count) + " like " + safe_text(dirs[0]));
    if (seen[m.index] >= 0)
      throw ConfigError(safe_text(dirs[n]), 0, 0, "", "shard " + std::to_string(m.index) + "/" + std::to_string(count) +
                                                         " given twice (also " + safe_text(dirs[std::size_t(seen[m.index])]) + ")");
    seen[m.index] = int(n);
  }
  for (std::uint64_t i = 0; i < count; ++i)
    if (seen[i] < 0)
      throw ConfigError("sweep merge", 0, 0, "", "shard " + std::to_string(i) + "/" + std::to_string(count) + " is missing");

  const std::uint64_t runs = meta[0].runs;
  const std::size_t per_run = meta[0].controllers;
  std::vector<std::ifstream> in(count);
  std::string header;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string& dir = dirs[std::size_t(seen[i])];
    const fs::path p = fs::path(dir) / "runs.csv";
    check_input_file(p, kRowsInput);  // a regular file (noted as an input: --out may not hold it)
    // The rows as written: their digest is in the shard's summary.json (an edited row is refused).
    const std::string digest = rows_digest(p.string());
    if (digest != meta[std::size_t(seen[i])].digest)
      throw ConfigError(display_path(p), 0, 0, "", "its rows do not match the digest in summary.json (" +
                                                       safe_text(meta[std::size_t(seen[i])].digest) + ", the file gives " +
                                                       digest + "): runs.csv was edited or damaged; run the shard again");
    in[i].open(p, std::ios::binary);
    std::string h;
    if (!in[i] || !std::getline(in[i], h)) throw ConfigError(display_path(p), 0, 0, "", "cannot read runs.csv");
    if (i == 0) header = h;
    else if (h != header) throw ConfigError(display_path(p), 1, 0, "", "header differs from the other shards'");
  }
  OutputOptions options;
  options.force = force;
  for (const auto& d : dirs) options.inputs.emplace_back(d);
  OutputDirectory out(out_dir, options);
  const fs::path csv_path = out.stage("runs.csv");
  {
    std::ofstream csv(csv_path, std::ios::binary);
    csv << header << '\n';
    std::string line, text;
    for (std::uint64_t r = 0; r < runs; ++r) {
      const std::uint64_t i = r % count;
      const std::string& dir = dirs[std::size_t(seen[i])];
      for (std::size_t c = 0; c < per_run; ++c) {
        if (!std::getline(in[i], line))
          throw ConfigError(safe_text(dir), 0, 0, "", "runs.csv ends before run " + std::to_string(r));
        std::uint64_t run = 0;
        const auto res = std::from_chars(line.data(), line.data() + line.size(), run);
        if (res.ec != std::errc() || run != r)
          throw ConfigError(safe_text(dir), 0, 0, "", "runs.csv: expected a row of run " + std::to_string(r));
        text += line;
        text += '\n';
      }
      if (text.size() > (1u << 20)) {
        throw_if_interrupted();
        csv << text;
        text.clear();
      }
    }
    csv << text;
    for (std::uint64_t i = 0; i < count; ++i)
      if (std::getline(in[i], line) && !line.empty())
        throw ConfigError(safe_text(dirs[std::size_t(seen[i])]), 0, 0, "",
                          "runs.csv holds rows beyond the " + std::to_string(runs) + " runs of its sweep");
    if (!csv) throw std::runtime_error("cannot write " + csv_path.string());
  }
  nlohmann::json whole = meta[0].sweep;
  whole["shard"] = nullptr;
  const nlohmann::json summary = sweep_summary(whole, csv_path.string());
  out.write_text("summary.json", summary.dump(2) + "\n");
  if (before_commit) before_commit(out, summary);
  out.commit();
}

}  // namespace dcservo::io
