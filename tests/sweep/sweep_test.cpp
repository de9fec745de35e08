// Sweeps (src/sweep/sweep_spec.cpp, src/sweep/sweep_runner.cpp, src/cli/sweep_command.cpp):
// draws follow their distributions and depend on (seed, run, key) only; rows
// do not depend on jobs or shards; merge gives the whole sweep's files; the
// statistics equal a direct sort; a replayed run gives its row; bad input is
// refused with the sweep file's line, exit status 2 and nothing written.
#include <gtest/gtest.h>

#include <csignal>
#include <functional>
#include <thread>
#include <chrono>
#include <sys/wait.h>
#include <unistd.h>

#include <sys/wait.h>

#include <algorithm>
#include <charconv>
#include <iomanip>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dcservo/gaussian_noise.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/sweep/sweep.hpp"

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo;
using namespace dcservo::io;

const char* kBase = R"(name = "sweep base"
duration_s = 0.2
integrator = "exact-zoh"
[plant]
attachment = "disk"
[reference]
type = "sine"
[[controller]]
type = "smc-adaptive"
[[controller]]
type = "pid"
name = "my pid"
)";

using dcservo::test::read;

Sweep load(const std::string& body, const std::string& base = kBase) {
  return load_sweep_string("scenario = \"base.toml\"\n" + body, "sweep.toml", base, "base.toml");
}

// The same names; that each column reads its own member is tests/figures_test.cpp.
TEST(Sweep, FigureColumnsAreTheKeysOfSummaryJson) {
  Figures f;
  f.has_estimates = true;
  std::set<std::string> keys, columns;
  const nlohmann::json j = figures_json(f);
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  for (auto n : sweep_figure_names()) columns.insert(std::string(n));
  EXPECT_EQ(keys, columns);
}

TEST(Sweep, UniformAndRelativeDrawsStayInTheirRange) {
  const Sweep sw = load(R"(runs = 2000
[[vary]]
key = "plant.resistance_ohm"
distribution = "uniform"
relative = [-0.1, 0.1]
[[vary]]
key = "controller.my pid.kp"
distribution = "uniform"
low = 2.0
high = 3.0
)");
  double lo = 1e9, hi = -1e9, sum = 0;
  for (std::uint64_t i = 0; i < sw.runs; ++i) {
    const auto v = sweep_draw(sw, i);
    ASSERT_GE(v[0], 8.4 * 0.9);
    ASSERT_LE(v[0], 8.4 * 1.1);
    ASSERT_GE(v[1], 2.0);
    ASSERT_LE(v[1], 3.0);
    lo = std::min(lo, v[0]);
    hi = std::max(hi, v[0]);
    sum += v[1];
  }
  EXPECT_LT(lo, 8.4 * 0.9 + 0.01);  // the whole range is used
  EXPECT_GT(hi, 8.4 * 1.1 - 0.01);
  EXPECT_NEAR(sum / 2000.0, 2.5, 0.03);  // 5σ of the mean of U(2, 3)
}

TEST(Sweep, NormalAndLognormalHaveTheirMoments) {
  const Sweep sw = load(R"(runs = 4000
seed = 3
[[vary]]
key = "plant.rotor_inertia_kgm2"
distribution = "normal"
relative_std = 0.1
[[vary]]
key = "plant.viscous_friction_nm_s_per_rad"
distribution = "lognormal"
median = 1e-3
sigma = 0.5
)");
  double s = 0, s2 = 0, l = 0, l2 = 0;
  for (std::uint64_t i = 0; i < sw.runs; ++i) {
    const auto v = sweep_draw(sw, i);
    s += v[0]; s2 += v[0] * v[0];
    const double y = std::log(v[1] / 1e-3);
    l += y; l2 += y * y;
  }
  const double n = 4000, mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 4e-6, 5 * 0.4e-6 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.4e-6, 0.4e-6 * 0.06);
  EXPECT_NEAR(l / n, 0.0, 5 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(l2 / n - (l / n) * (l / n)), 0.5, 0.03);
}

TEST(Sweep, GridsFormTheirProductAndDrawsDependOnlyOnSeedRunAndKey) {
  const Sweep sw = load(R"(runs = 6
[[vary]]
key = "sensor.counts_per_rev"
distribution = "grid"
values = [512, 1024, 2048]
[[vary]]
key = "controller.1.ki"
distribution = "grid"
relative = [0.0, 1.0]
)", std::string(kBase) + "[sensor]\nmodel = \"encoder\"\n");  // encoder keys apply to the encoder only
  std::set<std::pair<double, double>> seen;
  for (std::uint64_t i = 0; i < 6; ++i) {
    const auto v = sweep_draw(sw, i);
    seen.insert({v[0], v[1]});
  }
  EXPECT_EQ(seen.size(), 6U);
  EXPECT_TRUE(seen.count({2048, 20.0}));
  // The same key draws the same values whatever is varied next to it.
  const Sweep a = load("runs = 10\n[[vary]]\nkey = \"duration_s\"\ndistribution = \"uniform\"\nlow = 0.1\nhigh = 0.2\n");
  const Sweep b = load("runs = 10\n[[vary]]\nkey = \"duration_s\"\ndistribution = \"uniform\"\nlow = 0.1\nhigh = 0.2\n"
                       "[[vary]]\nkey = \"plant.inductance_h\"\ndistribution = \"uniform\"\nrelative = [0, 0.5]\n");
  for (std::uint64_t i = 0; i < 10; ++i) EXPECT_EQ(sweep_draw(a, i)[0], sweep_draw(b, i)[0]);
  EXPECT_NE(sweep_draw(a, 0)[0], sweep_draw(a, 1)[0]);
}

TEST(Sweep, RowsDoNotDependOnJobsOrShardsAndMergeGivesTheWhole) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / "merge";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Sweep sw = load(R"(runs = 23
[[vary]]
key = "plant.resistance_ohm"
distribution = "normal"
relative_std = 0.05
)");
  auto whole = [&](unsigned jobs) {
    std::ostringstream s;
    run_sweep(sw, {}, jobs, s);
    return s.str();
  };
  const std::string one = whole(1), two = whole(2);
  EXPECT_EQ(one, two);
  // Shards written as the CLI writes them, then merged in any order.
  std::vector<std::string> dirs;
  for (std::uint64_t k : {2, 0, 1}) {
    const fs::path d = dir / ("shard" + std::to_string(k));
    fs::create_directories(d);
    {
      std::ofstream csv(d / "runs.csv", std::ios::binary);
      csv << sweep_csv_header(sw);
      run_sweep(sw, {k, 3}, 2, csv);
    }
    std::ofstream(d / "summary.json") << sweep_summary(sweep_metadata(sw, {k, 3}), (d / "runs.csv").string()).dump(2);
    dirs.push_back(d.string());
  }
  merge_sweep_shards(dirs, (dir / "merged").string());
  EXPECT_EQ(read(dir / "merged" / "runs.csv"), sweep_csv_header(sw) + one);
  std::ofstream(dir / "whole.csv", std::ios::binary) << sweep_csv_header(sw) + one;
  const auto expected = sweep_summary(sweep_metadata(sw, {}), (dir / "whole.csv").string());
  EXPECT_EQ(nlohmann::json::parse(read(dir / "merged" / "summary.json")), expected);
  // A missing shard, a repeated one, or one of another sweep: refused, nothing written.
  EXPECT_THROW(merge_sweep_shards(std::vector<std::string>{dirs[0], dirs[1]}, (dir / "m2").string()), ConfigError);
  EXPECT_THROW(merge_sweep_shards(std::vector<std::string>{dirs[0], dirs[1], dirs[1], dirs[2]}, (dir / "m2").string()),
               ConfigError);
  const Sweep other = load("runs = 23\nseed = 2\n");
  const fs::path od = dir / "other";
  fs::create_directories(od);
  std::ofstream(od / "summary.json") << sweep_summary(sweep_metadata(other, {1, 3}), (dir / "whole.csv").string()).dump();
  EXPECT_THROW(merge_sweep_shards(std::vector<std::string>{dirs[0], od.string(), dirs[2]}, (dir / "m2").string()),
               ConfigError);
  EXPECT_FALSE(fs::exists(dir / "m2"));
}

TEST(Sweep, StatisticsEqualADirectSortOfTheColumn) {
  // A synthetic runs.csv, heavy-tailed (exp(8z)) with ties: long enough for the histogram refinement
  // (more than 2¹⁶ values), and short (collected at once). (n − 1)·q not an integer: interpolation matters.
  for (const std::size_t n : {std::size_t(150012), std::size_t(1001)}) {
    SCOPED_TRACE(n);
    const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / ("stats" + std::to_string(n));
    fs::create_directories(dir);
    const Sweep sw = load("runs = 1\n");
    std::vector<double> values;
    {
      std::ofstream csv(dir / "runs.csv", std::ios::binary);
      csv << sweep_csv_header(sw);
      GaussianNoise g(5);
      for (std::size_t i = 0; i < n; ++i) {
        const double x = i % 7 == 0 ? 1.0 : std::exp(8.0 * g.normal());
        values.push_back(x);
        csv << i << ",smc-adaptive," << std::setprecision(17) << x;
        for (std::size_t j = 1; j < sweep_figure_names().size(); ++j) csv << ",0";
        csv << ",0\n";
      }
  }
  auto meta = sweep_metadata(sw, {});
  const auto s = sweep_summary(meta, (dir / "runs.csv").string());
  const auto& rms = s["controllers"][0]["figures"]["rms_error_deg"];
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  auto pct = [&](double q) {
    const double h = double(n - 1) * q;
    const std::size_t k = std::size_t(std::floor(h));
    return sorted[k] + (h - std::floor(h)) * (sorted[std::min(k + 1, n - 1)] - sorted[k]);
  };
  EXPECT_EQ(rms["count"].get<std::size_t>(), n);
  EXPECT_EQ(rms["p5"].get<double>(), pct(0.05));
  EXPECT_EQ(rms["p50"].get<double>(), pct(0.50));
  EXPECT_EQ(rms["p95"].get<double>(), pct(0.95));
  EXPECT_EQ(rms["min"].get<double>(), sorted.front());
  EXPECT_EQ(rms["max"].get<double>(), sorted.back());
  EXPECT_EQ(values[rms["worst_run"].get<std::size_t>()], sorted.back());
  double mean = 0;
  for (double x : values) mean += x;
  mean /= double(n);
  EXPECT_DOUBLE_EQ(rms["mean"].get<double>(), mean);
  EXPECT_EQ(s["controllers"][1]["rows"].get<std::size_t>(), 0U);
  }
}

TEST(Sweep, AReplayedRunGivesItsRow) {
  const Sweep sw = load(R"(runs = 5
[[vary]]
key = "plant.resistance_ohm"
distribution = "uniform"
relative = [-0.2, 0.2]
[[vary]]
key = "controller.smc-adaptive.estimator.forgetting[1]"
distribution = "uniform"
low = 0.98
high = 0.999
)");
  const std::string rows = sweep_run_rows(sw, 3);
  const Scenario replay = load_scenario_string(sweep_scenario_toml(sw, 3), "replay.toml");
  EXPECT_EQ(replay.motor.resistance_ohm, sweep_draw(sw, 3)[0]);
  EXPECT_EQ(replay.controllers[0].smc()->estimator.rls.forgetting[1], sweep_draw(sw, 3)[1]);
  const ScenarioResult r = run_scenario(replay, false);
  std::ostringstream rms;
  char buf[32];
  *std::to_chars(buf, buf + 32, r.controllers[1].figures.rms_error_deg).ptr = 0;
  EXPECT_NE(rows.find(",my pid,"), std::string::npos);
  EXPECT_NE(rows.find(std::string(",") + buf + ","), std::string::npos) << rows;
  // The design model travels as [design_plant]: the base's nominal plant, not the varied one.
  EXPECT_TRUE(replay.has_design_plant);
  EXPECT_EQ(replay.nominal.resistance_ohm, sw.base.nominal.resistance_ohm);
  EXPECT_EQ(replay.nominal.inertia_kgm2, sw.base.nominal.inertia_kgm2);
  EXPECT_NE(replay.motor.resistance_ohm, sw.base.motor.resistance_ohm);
}

/// A sweep of `runs` runs that varies only the plant's resistance, ±20 %.
std::string resistance_sweep(int runs) {
  return "runs = " + std::to_string(runs) +
         "\n[[vary]]\nkey = \"plant.resistance_ohm\"\ndistribution = \"uniform\"\nrelative = [-0.2, 0.2]\n";
}

// A run designs on the base's nominal plant. When no [[vary]] key is a
// controller's (nor the sample time), the runs reuse the base's loaded
// controllers: the sweep solves each LQR's Riccati equation once, at its load,
// and never per run. When one is, each run reads its controllers and solves
// once per LQR, on the base's nominal (not on the varied plant, and not twice).
TEST(Sweep, EachLqrIsSolvedOncePerSweepOrOncePerRunWhenItsKeysVary) {
  std::string base = kBase;
  base += "[[controller]]\ntype = \"lqr\"\nname = \"a\"\n[[controller]]\ntype = \"lqr\"\nname = \"b\"\nq = [400.0, 1.0]\n";
  const std::string plant_only = resistance_sweep(4);
  for (const bool controller_varies : {false, true}) {
    const std::uint64_t at_load = riccati_solves();
    const Sweep sw = load(plant_only + (controller_varies ? "[[vary]]\nkey = \"controller.b.r_weight\"\n"
                                                            "distribution = \"uniform\"\nlow = 0.5\nhigh = 2.0\n"
                                                          : ""), base);
    // the base's load, and run 0's when it reads its controllers
    EXPECT_EQ(riccati_solves() - at_load, controller_varies ? 4u : 2u);
    const std::uint64_t per_run = controller_varies ? 2 : 0;
    const LqrParameters<double> a_at_base = nominal_lqr(sw.base.controllers[2].lqr()->weights, sw.base.nominal, "base");
    for (std::uint64_t run = 0; run < sw.runs; ++run) {
      const std::uint64_t before = riccati_solves();
      const Scenario sc = sweep_scenario(sw, run);
      EXPECT_EQ(riccati_solves() - before, per_run) << "run " << run;
      EXPECT_NE(sc.motor.resistance_ohm, sw.base.motor.resistance_ohm);
      EXPECT_EQ(sc.nominal.resistance_ohm, sw.base.nominal.resistance_ohm);
      EXPECT_EQ(sc.controllers[2].lqr()->gains.gain, a_at_base.gain);
      const LqrSpec& b = *sc.controllers[3].lqr();
      EXPECT_EQ(b.gains.gain, nominal_lqr(b.weights, sw.base.nominal, "run").gain);
      if (controller_varies) {
        EXPECT_NE(b.weights.r_weight, sw.base.controllers[3].lqr()->weights.r_weight);
      }
    }
    std::ostringstream rows;
    const std::uint64_t before = riccati_solves();
    run_sweep(sw, {}, 2, rows);
    EXPECT_EQ(riccati_solves() - before, per_run * sw.runs);
  }
}

// Reusing the base's controllers is a shortcut, not a different load: a sweep
// whose controllers are read on every run (a controller key varied over the
// one value the base gives it) writes the same figures in every row.
TEST(Sweep, ReusedControllersGiveTheRowsOfControllersReadEveryRun) {
  std::string base = kBase;
  base += "[[controller]]\ntype = \"lqr\"\nname = \"a\"\n";
  const std::string plant = resistance_sweep(6);
  const Sweep reused = load(plant, base);
  std::ostringstream r_weight;
  r_weight << std::setprecision(17) << reused.base.controllers[2].lqr()->weights.r_weight;
  const Sweep read = load(plant + "[[vary]]\nkey = \"controller.a.r_weight\"\ndistribution = \"grid\"\nvalues = [" +
                              r_weight.str() + "]\n", base);
  std::ostringstream a, b;
  run_sweep(reused, {}, 1, a);
  run_sweep(read, {}, 1, b);
  // drop the second run's extra column (the constant r_weight, the 4th field)
  std::istringstream in(b.str());
  std::string line, stripped;
  while (std::getline(in, line)) {
    std::size_t c = 0;
    for (int n = 0; n < 3; ++n) c = line.find(',', c) + 1;
    stripped += line.substr(0, c) + line.substr(line.find(',', c) + 1) + "\n";
  }
  const std::string rows = a.str();
  EXPECT_EQ(rows, stripped);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 6 * 3);
}

// The base scenario's reference table is shared only by runs whose reference,
// sample time and duration are the base's: every row equals the row of the run
// tabulating its own reference, whichever of those keys the sweep varies. On
// a step, its start time, a shorter duration or another sample time changes
// neither the first nor the last sample, which is all
// ClosedLoop::use_reference_table compares.
TEST(Sweep, TheSharedReferenceTableGivesTheRowsOfEachRunsOwn) {
  const std::vector<ReferenceSample<double>> unused;
  std::string step_base = kBase;
  step_base.replace(step_base.find("type = \"sine\""), 13, "type = \"step\"\nstart_s = 0.05\namplitude_rad = 0.5");
  for (const bool step : {false, true})
  for (const char* key : {"plant.resistance_ohm", "reference.amplitude_rad", "reference.frequency_hz",
                          "sample_time_s", "duration_s", "reference.start_s"}) {
    if (std::string(key) == (step ? "reference.frequency_hz" : "reference.start_s")) continue;  // not of this type
    SCOPED_TRACE(std::string(key) + (step ? " (step)" : " (sine)"));
    const Sweep sw = load("runs = 3\n[[vary]]\nkey = \"" + std::string(key) +
                              "\"\ndistribution = \"uniform\"\nrelative = [-0.3, 0.3]\n",
                          step ? step_base : std::string(kBase));
    const std::vector<ReferenceSample<double>> base = reference_table<double>(sw.base);
    ASSERT_FALSE(base.empty());
    for (std::uint64_t run = 0; run < 3; ++run)
      EXPECT_EQ(sweep_run_rows(sw, run, nullptr, base), sweep_run_rows(sw, run, nullptr, unused)) << run;
  }
}

TEST(Sweep, ADivergingRunIsAFlaggedRow) {
  const Sweep sw = load(R"(runs = 2
[[vary]]
key = "controller.my pid.kp"
distribution = "grid"
values = [5.5, 1e300]
[[vary]]
key = "plant.voltage_limit_v"
distribution = "grid"
values = [1e308]
)");
  std::size_t flagged = 0;
  EXPECT_NO_THROW((void)sweep_run_rows(sw, 0, &flagged));
  EXPECT_EQ(flagged, 0U);
  const std::string rows = sweep_run_rows(sw, 1, &flagged);
  EXPECT_EQ(flagged, 1U);
  EXPECT_NE(rows.find(",1\n"), std::string::npos);
}

TEST(Sweep, BadInputIsRefusedWithTheSweepFilesLine) {
  auto message = [](const std::string& body, const std::string& base = kBase) {
    try {
      (void)load(body, base);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string v = "runs = 3\n[[vary]]\n";
  EXPECT_NE(message("runs = 0\n").find("sweep.toml:2"), std::string::npos);
  EXPECT_NE(message("runs = 1000000001\n").find("out of range"), std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistence_ohm\"\ndistribution = \"grid\"\nvalues = [1.0]\n").find("unknown key"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.attachment\"\ndistribution = \"grid\"\nvalues = [1.0]\n").find("not a numeric"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"controller.pid.kp\"\ndistribution = \"grid\"\nvalues = [1.0]\n").find("no controller"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistance_ohm\"\ndistribution = \"uniform\"\nlow = 3.0\nhigh = 2.0\n")
                .find("sweep.toml:6"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistance_ohm\"\ndistribution = \"uniform\"\n")
                .find("needs low and high, or relative = [lo, hi]"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistance_ohm\"\ndistribution = \"normal\"\nstd = -1.0\n").find("< 0"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistance_ohm\"\ndistribution = \"grid\"\nvalues = []\n").find("empty grid"),
            std::string::npos);
  EXPECT_NE(message(v + "key = \"plant.resistance_ohm\"\ndistribution = \"triangle\"\n").find("allowed: one of"),
            std::string::npos);
  // The design model is the base's for every run: varying it would not reach the rows.
  EXPECT_NE(message(v + "key = \"design_plant.resistance_ohm\"\ndistribution = \"grid\"\nvalues = [1.0]\n",
                    std::string(kBase) + "[design_plant]\nresistance_ohm = 8.0\n")
                .find("the design model is the base scenario's"),
            std::string::npos);
  // The base scenario's own file:line message, after the sweep file's.
  EXPECT_NE(message("runs = 2\n", "duration_s = -1.0\n[[controller]]\ntype = \"pid\"\n")
                .find("sweep.toml:1: key 'scenario': the base scenario does not load: base.toml:1:14"),
            std::string::npos);
}

using dcservo::test::CliResult;
CliResult cli(const std::string& args, const fs::path& dir, const std::string& env = "") {
  return dcservo::test::run_cli(args, dir, env);
}

TEST(Sweep, CliShardsMergeAndRefusals) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / "cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << kBase;
  std::ofstream(dir / "sweep.toml") << "scenario = \"base.toml\"\nruns = 7\n[[vary]]\nkey = \"plant.resistance_ohm\"\n"
                                       "distribution = \"uniform\"\nrelative = [-0.1, 0.1]\n";
  const std::string f = "\"" + (dir / "sweep.toml").string() + "\"";
  auto d = [&](const std::string& name) { return "\"" + (dir / name).string() + "\""; };
  ASSERT_EQ(cli("sweep " + f + " --out " + d("whole") + " --jobs 2 --no-plots", dir).status, 0);
  ASSERT_EQ(cli("sweep " + f + " --out " + d("s0") + " --shard 0/2", dir).status, 0);
  ASSERT_EQ(cli("sweep " + f + " --out " + d("s1") + " --shard 1/2", dir).status, 0);
  ASSERT_EQ(cli("sweep merge " + d("s1") + " " + d("s0") + " --out " + d("merged"), dir).status, 0);
  EXPECT_EQ(read(dir / "merged" / "runs.csv"), read(dir / "whole" / "runs.csv"));
  EXPECT_EQ(read(dir / "merged" / "summary.json"), read(dir / "whole" / "summary.json"));
  ASSERT_EQ(cli("sweep " + f + " --run 4 --out " + d("r4"), dir).status, 0);
  EXPECT_TRUE(fs::exists(dir / "r4" / "my_pid.csv"));
  EXPECT_TRUE(fs::exists(dir / "r4" / "scenario.toml"));
  for (const std::string& args : {"sweep " + f + " --out " + d("x") + " --shard 2/2",
                                 "sweep " + f + " --out " + d("x") + " --shard 1",
                                 "sweep merge " + d("s0") + " --out " + d("x"),
                                 "sweep merge " + d("s0") + " " + d("s0") + " " + d("s1") + " --out " + d("x")}) {
    const CliResult r = cli(args, dir);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << args;
    EXPECT_FALSE(fs::exists(dir / "x")) << args;
  }
}


/// A sweep folder written by the CLI, its summary.json edited by `edit`.
void edit_summary(const fs::path& dir, const std::function<void(nlohmann::json&)>& edit) {
  auto j = nlohmann::json::parse(read(dir / "summary.json"));
  edit(j);
  std::ofstream(dir / "summary.json") << j.dump(2);
}

TEST(Sweep, MergeChecksShardMetadataAndTheDigestOfTheRows) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / "merge_checks";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << kBase;
  std::ofstream(dir / "sweep.toml") << "scenario = \"base.toml\"\nruns = 5\n[[vary]]\nkey = \"plant.resistance_ohm\"\n"
                                       "distribution = \"uniform\"\nrelative = [-0.1, 0.1]\n";
  auto d = [&](const std::string& name) { return "\"" + (dir / name).string() + "\""; };
  for (const char* k : {"0", "1"})
    ASSERT_EQ(cli("sweep " + d("sweep.toml") + " --quiet --out " + d(std::string("s") + k) + " --shard " + k + "/2", dir).status, 0);
  // The digest of runs.csv is written with the rows, in summary.json.
  const auto summary = nlohmann::json::parse(read(dir / "s0" / "summary.json"));
  ASSERT_TRUE(summary.contains("rows_digest"));
  EXPECT_EQ(summary["rows_digest"], rows_digest((dir / "s0" / "runs.csv").string()));
  ASSERT_EQ(cli("sweep merge " + d("s0") + " " + d("s1") + " --no-plots --out " + d("m"), dir).status, 0);
  // Broken metadata: exit 2 naming the file and the key, never a crash or a raw exception.
  struct Case {
    const char* key;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Case> cases = {
      {"sweep.shard.count", [](nlohmann::json& j) { j["sweep"]["shard"]["count"] = 0; }},
      {"sweep.shard.index", [](nlohmann::json& j) { j["sweep"]["shard"]["index"] = 7; }},
      {"sweep.shard.count", [](nlohmann::json& j) { j["sweep"]["shard"]["count"] = "2"; }},
      {"sweep.shard.index", [](nlohmann::json& j) { j["sweep"]["shard"]["index"] = -1; }},
      {"sweep.runs", [](nlohmann::json& j) { j["sweep"]["runs"] = 5.5; }},
      {"sweep.runs", [](nlohmann::json& j) { j["sweep"].erase("runs"); }},
      {"sweep.controllers", [](nlohmann::json& j) { j["sweep"]["controllers"] = 3; }},
      {"sweep.controllers", [](nlohmann::json& j) { j["sweep"]["controllers"] = nlohmann::json::array(); }},
      {"sweep.hash", [](nlohmann::json& j) { j["sweep"]["hash"] = 12; }},
      {"sweep.shard", [](nlohmann::json& j) { j["sweep"]["shard"] = "0/2"; }},
      {"sweep", [](nlohmann::json& j) { j["sweep"] = nlohmann::json::array(); }},
      {"rows_digest", [](nlohmann::json& j) { j.erase("rows_digest"); }},
  };
  const std::string original = read(dir / "s1" / "summary.json");
  for (const auto& c : cases) {
    std::ofstream(dir / "s1" / "summary.json") << original;
    edit_summary(dir / "s1", c.edit);
    const CliResult r = cli("sweep merge " + d("s0") + " " + d("s1") + " --no-plots --out " + d("x"), dir);
    EXPECT_EQ(r.status, 2) << c.key << ": " << r.err;
    EXPECT_NE(r.err.find("s1/summary.json"), std::string::npos) << c.key << ": " << r.err;
    EXPECT_NE(r.err.find("key '" + std::string(c.key) + "'"), std::string::npos) << c.key << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "x"));
  }
  std::ofstream(dir / "s1" / "summary.json") << original;
  // An edited row (a figure changed, the row count unchanged): refused by the digest.
  std::string rows = read(dir / "s1" / "runs.csv");
  const std::size_t second_line = rows.find('\n') + 1;
  const std::size_t comma = rows.find(',', rows.find(',', rows.find(',', second_line) + 1) + 1);
  rows[comma + 1] = rows[comma + 1] == '9' ? '8' : '9';
  std::ofstream(dir / "s1" / "runs.csv", std::ios::binary) << rows;
  const CliResult r = cli("sweep merge " + d("s0") + " " + d("s1") + " --no-plots --out " + d("x"), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("do not match the digest"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST(Sweep, CliRefusesANegativeRunAndTooManyJobs) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / "run_and_jobs";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << kBase;
  std::ofstream(dir / "sweep.toml") << "scenario = \"base.toml\"\nruns = 3\n";
  const std::string f = "\"" + (dir / "sweep.toml").string() + "\"", out = "\"" + (dir / "x").string() + "\"";
  CliResult r = cli("sweep " + f + " --run -5 --no-plots --out " + out, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--run -5"), std::string::npos) << r.err;
  r = cli("sweep " + f + " --jobs 100000 --no-plots --out " + out, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("allowed: 0"), std::string::npos) << r.err;
  r = cli("tune \"" + (dir / "base.toml").string() + "\" --jobs 100000 --no-plots --out " + out, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x"));
}

int staging_count(const fs::path& parent) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(parent)) n += e.path().filename().string().find(".partial-") != std::string::npos;
  return n;
}

TEST(Sweep, SigtermAndAThreadThatCannotStartLeaveOnlyThePreviousResult) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "sweep_test" / "signals";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << kBase;
  std::ofstream(dir / "small.toml") << "scenario = \"base.toml\"\nruns = 2\n";
  std::ofstream(dir / "big.toml") << "scenario = \"base.toml\"\nruns = 100000000\n";  // hours of work
  const std::string out = "\"" + (dir / "out").string() + "\"";
  ASSERT_EQ(cli("sweep \"" + (dir / "small.toml").string() + "\" --quiet --no-plots --out " + out, dir).status, 0);
  const std::string before = read(dir / "out" / "summary.json");
  // A thread the system refuses (the seam of parallel_for.hpp): exit 1 with a message, no staging.
  std::ofstream(dir / "medium.toml") << "scenario = \"base.toml\"\nruns = 3000\n";  // seconds, were no thread refused
  CliResult r = cli("sweep \"" + (dir / "medium.toml").string() + "\" --jobs 4 --quiet --no-plots --out " + out, dir,
                    "DCSERVO_TEST_THREAD_START_FAILS=2");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("cannot start worker thread 2 of 4"), std::string::npos) << r.err;
  EXPECT_EQ(staging_count(dir), 0);
  EXPECT_EQ(read(dir / "out" / "summary.json"), before);
  // SIGTERM mid-sweep: the process ends by the signal and removes its staging folder.
  const std::string cmd = "exec \"" + std::string(std::getenv("DCSERVO_CLI_UNDER_TEST") ? std::getenv("DCSERVO_CLI_UNDER_TEST") : DCSERVO_CLI) +
                          "\" sweep \"" + (dir / "big.toml").string() + "\" --jobs 2 --quiet --no-plots --out " + out;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int k = 0; k < 2000 && staging_count(dir) == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // rows are being written
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(staging_count(dir), 0) << "the staging folder is removed";
  EXPECT_EQ(read(dir / "out" / "summary.json"), before);
}
}  // namespace
