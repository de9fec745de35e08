// `dcservo sweep FILE --out D [--jobs N] [--shard I/N] [--run i]` and
// `dcservo sweep merge D0 D1 ... --out M` (docs/model.md §13): Monte Carlo
// runs of a scenario over varied keys, on every core, in shards, joined by
// merge; `--run i` replays one run with its full time series.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/parallel_for.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/sweep/sweep.hpp"
#include "dcservo/sweep/sweep_report.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

struct SweepOptions {
  std::string file;
  std::filesystem::path out_dir;
  unsigned jobs = 0;
  std::string shard;
  long long run = -1;
  bool run_given = false;  // --run was on the command line
  bool force = false;
  bool quiet = false;
  bool plots = true;
  std::string python = kDefaultPython;
  std::vector<std::string> merge_dirs;
  std::filesystem::path merge_out;
};

SweepShard parse_shard(const std::string& text, const std::string& file) {
  const std::size_t slash = text.find('/');
  auto bad = [&](const std::string& why) -> ConfigError {
    return ConfigError(file, 0, 0, "", "--shard " + text + ": " + why + " (allowed: I/N with 0 ≤ I < N)");
  };
  if (slash == std::string::npos) throw bad("expected I/N");
  SweepShard s;
  try {
    std::size_t used = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    if (a.empty() || b.empty() || a[0] == '-' || b[0] == '-') throw bad("expected I/N");
    s.index = std::stoull(a, &used);
    if (used != a.size()) throw bad("expected I/N");
    s.count = std::stoull(b, &used);
    if (used != b.size()) throw bad("expected I/N");
  } catch (const std::logic_error&) {
    throw bad("expected I/N");
  }
  if (s.count == 0) throw bad("N must be at least 1");
  if (s.index >= s.count) throw bad("I must be less than N");
  return s;
}

void print_progress(const SweepProgress& p, std::chrono::steady_clock::time_point start, std::size_t per_run) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = elapsed > 0 ? double(p.done) / elapsed : 0.0;
  const double eta = rate > 0 ? double(p.total - p.done) / rate : 0.0;
  std::fprintf(stderr, "\rsweep: %llu/%llu runs (%zu rows each), %.0f runs/s, ETA %.0f s   ",
               static_cast<unsigned long long>(p.done), static_cast<unsigned long long>(p.total), per_run, rate, eta);
  if (p.done == p.total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

/// tables.html, the figures and report.html into the staged folder (unless --no-plots);
/// false, with a notice, when the plotter fails: runs.csv and summary.json stay complete.
bool draw_sweep_report(OutputDirectory& out, const nlohmann::json& summary, const SweepOptions& o) {
  if (!o.plots) return false;
  out.write_text("tables.html", sweep_tables_html(summary));
  std::vector<std::string> args{"sweep", out.staging().string(), "--html"};
  if (o.quiet) args.push_back("--quiet");
  if (run_python_module(o.python, "dcservo.plot", args) == 0) return true;
  std::cerr << "notice: the sweep figures were not drawn (" << safe_text(o.python)
            << " -m dcservo.plot sweep failed; install python3-matplotlib and python3-pandas, or pass --no-plots); "
               "runs.csv and summary.json are complete\n";
  return false;
}

int run_sweep_command(const SweepOptions& o) {
  if (o.file.empty()) throw ConfigError("sweep", 0, 0, "", "missing FILE (usage: dcservo sweep FILE --out D)");
  if (o.out_dir.empty()) throw ConfigError(o.file, 0, 0, "", "missing --out D");
  const SweepShard shard = o.shard.empty() ? SweepShard{} : parse_shard(o.shard, o.file);
  if (o.run_given && o.run < 0)
    throw ConfigError(o.file, 0, 0, "", "--run " + std::to_string(o.run) + " out of range (allowed: a run index ≥ 0)");
  const Sweep sw = load_sweep_file(o.file);

  if (o.run_given) {  // replay one run with its full results
    if (std::uint64_t(o.run) >= sw.runs)
      throw ConfigError(o.file, 0, 0, "", "--run " + std::to_string(o.run) + " out of range (allowed: 0 … " +
                                              std::to_string(sw.runs - 1) + ")");
    const auto run = std::uint64_t(o.run);
    const Scenario sc = sweep_scenario(sw, run);
    OutputDirectory out(o.out_dir, {false, o.force});  // refuses before the work
    const ScenarioResult result = run_scenario(sc, true, [] { throw_if_interrupted(); });
    out.write_text("scenario.toml", sweep_scenario_toml(sw, run));
    write_scenario_result(out, result);
    out.commit();
    if (!o.quiet)
      std::cout << "run " << run << " of " << o.file << ": wrote " << (o.out_dir / "scenario.toml").string()
                << ", summary.json and " << result.controllers.size() << " CSV file(s)\n";
    return 0;
  }

  check_jobs(o.jobs, "--jobs");
  OutputDirectory out(o.out_dir, {false, o.force});  // refuses before the work
  const std::filesystem::path csv_path = out.stage("runs.csv");
  std::uint64_t diverged = 0;
  {
    std::ofstream csv(csv_path, std::ios::binary);
    csv << sweep_csv_header(sw);
    const bool tty = ::isatty(STDERR_FILENO) == 1 && !o.quiet;
    const auto start = std::chrono::steady_clock::now();
    const std::size_t per_run = sw.base.controllers.size();
    diverged = run_sweep(sw, shard, o.jobs, csv, [&](const SweepProgress& p) {
      if (tty) print_progress(p, start, per_run);
    });
    csv.close();
    if (!csv) throw std::runtime_error("cannot write " + csv_path.string());
  }
  const nlohmann::json summary = sweep_summary(sweep_metadata(sw, shard), csv_path.string());
  out.write_text("summary.json", summary.dump(2) + "\n");
  // Figures and report.html for a whole sweep; a shard's are drawn after the merge.
  const bool plotted = shard.count == 1 && draw_sweep_report(out, summary, o);
  out.commit();
  if (!o.quiet) {
    std::cout << o.file << ": " << sw.runs << " runs"
              << (shard.count > 1 ? " (shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) + ")" : "")
              << " of " << sw.scenario_source << "\n\n"
              << sweep_terminal_table(summary) << "\nwrote " << (o.out_dir / "runs.csv").string() << " and summary.json"
              << (plotted ? ", report.html and the sweep figures" : "");
    if (diverged > 0) std::cout << "; " << diverged << " row(s) diverged (flagged)";
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  auto* sweep = app.add_subcommand("sweep", "Monte Carlo sweep of a scenario over varied keys (docs/sweeps.md)");
  sweep->add_option("FILE", o->file, "Sweep TOML file (scenario, runs, seed, [[vary]])");
  sweep->add_option("--out", o->out_dir, "Output folder: runs.csv and summary.json (or one run's results with --run)");
  sweep->add_option("--jobs", o->jobs, "Threads (0: one per core)")->capture_default_str();
  sweep->add_option("--shard", o->shard, "Run only shard I of N: the runs i with i mod N = I (e.g. 3/8)");
  sweep->add_option("--run", o->run, "Replay run i: its scenario.toml, summary.json and full CSVs");
  sweep->add_flag("--quiet", o->quiet, "Print nothing on success");
  add_force_flag(sweep, o->force);
  sweep->add_flag("!--no-plots", o->plots, "Skip the figures and report.html (no Python needed)");
  sweep->add_option("--python", o->python, "Python interpreter with matplotlib and pandas (started without a shell)")
      ->capture_default_str();
  auto* merge = sweep->add_subcommand("merge", "Join the output folders of every shard into one sweep result");
  merge->add_option("DIRS", o->merge_dirs, "Shard output folders")->required();
  merge->add_option("--out", o->merge_out, "Output folder of the merged sweep")->required();
  merge->add_flag("!--no-plots", o->plots, "Skip the figures and report.html (no Python needed)");
  merge->add_option("--python", o->python, "Python interpreter with matplotlib and pandas (started without a shell)")
      ->capture_default_str();
  merge->add_flag("--quiet", o->quiet, "Print nothing on success");
  add_force_flag(merge, o->force);
  sweep->require_subcommand(0, 1);
  return {sweep, [o, sweep, merge] {
           return run_interruptible([&] {
            o->run_given = sweep->count("--run") > 0;
            if (merge->parsed()) {
              bool plotted = false;
              merge_sweep_shards(o->merge_dirs, o->merge_out.string(),
                                 [&](OutputDirectory& out, const nlohmann::json& summary) {
                                   plotted = draw_sweep_report(out, summary, *o);
                                 },
                                 o->force);
              if (!o->quiet)
                std::cout << "merged " << o->merge_dirs.size() << " shard(s) into " << o->merge_out.string()
                          << (plotted ? " (with report.html and the sweep figures)" : "") << "\n";
              return 0;
            }
            return run_sweep_command(*o);
           });
          }};
}

}  // namespace dcservo::cli
