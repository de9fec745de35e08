// Tests of tuning.hpp and `dcservo tune`: the same seed gives the same tuned
// gains (also on a different thread count); the result is never worse than the
// input (gains no search point beats are kept as they are), and
// tuned.toml, reloaded through the loader, reproduces the reported objective;
// a scenario no gains can run within the saturation limit exits with 3 and
// writes nothing; a gain written as 0 is held at 0 and a negative one refused.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/lab/tuning.hpp"

#include "test_files.hpp"

namespace {

using namespace dcservo::io;
namespace fs = std::filesystem;

const std::string kScenario = R"(name = "short sine"
duration_s = 0.6
[plant]
attachment = "disk"
[reference]
type = "sine"
[[controller]]
type = "pid"
name = "pid"
[[controller]]
type = "smc-adaptive"
name = "smc-adaptive"
[[controller]]
type = "lqr"
name = "lqr"
)";

TuningOptions small_budget() {
  TuningOptions o;
  o.global_evaluations_per_gain = 8;
  o.local_evaluations_per_gain = 4;
  return o;
}

TEST(Tuning, SameSeedSameGainsOnAnyThreadCount) {
  const std::vector<Scenario> set{load_scenario_string(kScenario, "s.toml")};
  TuningOptions o = small_budget();
  o.jobs = 2;
  const TuningResult a = tune(set, o);
  o.jobs = 1;
  const TuningResult b = tune(set, o);
  ASSERT_EQ(a.controllers.size(), 3u);
  for (std::size_t i = 0; i < a.controllers.size(); ++i) {
    EXPECT_EQ(a.controllers[i].tuned.gains, b.controllers[i].tuned.gains) << a.controllers[i].name;
    EXPECT_EQ(a.controllers[i].evaluations, b.controllers[i].evaluations);
  }
}

TEST(Tuning, NeverWorseThanTheInputAndTunedTomlReproducesTheObjective) {
  const std::vector<Scenario> set{load_scenario_string(kScenario, "s.toml")};
  const TuningResult r = tune(set, small_budget());
  const Scenario reloaded = load_scenario_string(tuned_toml(kScenario, r), "tuned.toml");
  ASSERT_EQ(reloaded.controllers.size(), 3u);
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const auto& c = r.controllers[i];
    EXPECT_LE(c.tuned.objective, c.initial.objective) << c.name;
    EXPECT_EQ(reloaded.controllers[i].name, c.name);
    EXPECT_EQ(reloaded.controllers[i].type(), c.type);
    const Evaluation again = evaluate(reloaded.controllers[i], set, r.options);
    EXPECT_NEAR(again.objective, c.tuned.objective, 1e-9 * c.tuned.objective) << c.name;
  }
}

TEST(Tuning, InputGainsNoSearchPointBeatsAreKept) {
  // Tune once; then start from those gains with only DIRECT-L's first batch
  // (the same points the first run started from, before its polish): nothing
  // in it beats the polished gains, so the input's gains come back unchanged.
  const std::vector<Scenario> set{load_scenario_string(kScenario, "s.toml")};
  const TuningResult first = tune(set, small_budget());
  const std::vector<Scenario> again{load_scenario_string(tuned_toml(kScenario, first), "tuned.toml")};
  TuningOptions o;
  o.global_evaluations_per_gain = 1;
  o.local_evaluations_per_gain = 0;
  const TuningResult r = tune(again, o);
  int kept = 0;
  for (const auto& c : r.controllers) {
    EXPECT_LE(c.tuned.objective, c.initial.objective) << c.name;
    if (c.kept_input) {
      ++kept;
      EXPECT_EQ(c.tuned.gains, c.initial.gains) << c.name;
    }
  }
  EXPECT_GE(kept, 1);
}

TEST(Tuning, AGainWrittenAsZeroIsHeldThereAndANegativeOneIsRefused) {
  // log(0) is −inf: searched, it would give the optimisers infinite bounds. A PD stays a PD.
  const std::string pd = "duration_s = 0.6\n[plant]\nattachment = \"disk\"\n[reference]\ntype = \"sine\"\n"
                         "[[controller]]\ntype = \"pid\"\nname = \"pd\"\nkp = 5.0\nki = 0.0\nkd = 0.2\n";
  TuningOptions o = small_budget();
  o.local_evaluations_per_gain = 10;  // enough for BOBYQA to run its model steps
  const TuningResult r = tune({load_scenario_string(pd, "pd.toml")}, o);
  const ControllerTuning& c = r.controllers.at(0);
  EXPECT_EQ(c.tuned.gains.at(1), 0.0);
  EXPECT_EQ(c.bounds.at(1).lower, 0.0);
  EXPECT_EQ(c.bounds.at(1).upper, 0.0);
  for (const Evaluation& e : c.tried) EXPECT_EQ(e.gains.at(1), 0.0);
  EXPECT_LE(c.global_evaluations, 2 * o.global_evaluations_per_gain);  // two gains searched, not three
  EXPECT_LE(c.evaluations, 1 + 2 * (o.global_evaluations_per_gain + o.local_evaluations_per_gain));
  EXPECT_GT(c.local_evaluations, 0);
  EXPECT_NE(c.tuned.gains.at(0), 5.0);  // the other two gains were searched
  std::string negative = pd;
  negative.replace(negative.find("ki = 0.0"), 8, "ki = -1.0");
  try {
    (void)tune({load_scenario_string(negative, "neg.toml")}, o);
    ADD_FAILURE() << "a negative gain was tuned";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.pd.ki"), std::string::npos) << e.what();
  }
}

TEST(Tuning, NoFeasibleGainsExitsWithThreeAndWritesNothing) {
  const fs::path dir = fs::path(DCSERVO_BINARY_DIR) / "tuning_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A 0.01 V supply cannot follow a 90°/s ramp: every run saturates throughout.
  std::ofstream(dir / "s.toml") << "name = \"starved\"\nduration_s = 0.3\n[plant]\nvoltage_limit_v = 0.01\n"
                                   "[reference]\ntype = \"ramp\"\n[[controller]]\ntype = \"pid\"\n";
  const auto r = dcservo::test::run_cli("tune \"" + (dir / "s.toml").string() +
                                            "\" --global-evaluations-per-gain 4 --local-evaluations-per-gain 2 --no-plots --out \"" +
                                            (dir / "out").string() + "\"", dir);
  EXPECT_EQ(r.status, 3);
  const std::string& text = r.err;
  EXPECT_NE(text.find("kp = "), std::string::npos) << text;  // the gains it tried
  EXPECT_FALSE(fs::exists(dir / "out"));
}


TEST(Tuning, ADivergedRunIsInfeasibleEvenWithFiniteFigures) {
  // A 1000 rad/s ramp outruns the motor: the error passes the divergence bound and the run stops,
  // its figures finite over the samples it ran. Saturation alone would not refuse it (limit 1.0).
  const Scenario sc = load_scenario_string("duration_s = 0.5\n[reference]\ntype = \"ramp\"\nslope_rad_per_s = 1000.0\n"
                                           "[[controller]]\ntype = \"pid\"\n", "diverging.toml");
  const ControllerResult r = run_controller<double>(sc, 0, false);
  ASSERT_TRUE(r.diverged_at_s.has_value());
  ASSERT_TRUE(std::isfinite(r.figures.rms_error_deg) && std::isfinite(r.figures.energy_paper_j));
  TuningOptions o;
  o.max_saturation = 1.0;
  const Evaluation e = evaluate(sc.controllers[0], {sc}, o);
  EXPECT_FALSE(e.feasible);
  EXPECT_GE(e.objective, kInfeasible);
}
}  // namespace

namespace {

TEST(TunedToml, KeepsTheFilesCommentsAndOrderAndWritesShortestNumbers) {
  const std::string text =
      "# my motor: read the comments\n"
      "name = \"lab\"   # the name\n"
      "duration_s = 1.0\n"
      "\n"
      "[[controller]]\n"
      "type = \"pid\"\n"
      "name = \"pid\"\n"
      "kp = 5.5 # proportional\n"
      "kd = 0.25\n"
      "\n"
      "[[controller]]\n"
      "# weights\n"
      "type = \"lqr\"\n"
      "q = [1000.0, 1.0]  # Q\n"
      "r_weight = 1.0\n";
  dcservo::io::TuningResult r;
  dcservo::io::ControllerTuning pid, lqr;
  pid.type = dcservo::io::ControllerType::pid;
  pid.tuned.gains = {0.5376, 12.25, 0.1};
  lqr.type = dcservo::io::ControllerType::lqr;
  lqr.tuned.gains = {2.5e5, 3.0};
  r.controllers = {pid, lqr};
  r.scenarios = {"lab.toml"};
  const std::string out = dcservo::io::tuned_toml(text, r);
  // Line for line the original, the gains' values replaced; ki (not written) follows the table's last key.
  const std::string expected =
      "# my motor: read the comments\n"
      "name = \"lab\"   # the name\n"
      "duration_s = 1.0\n"
      "\n"
      "[[controller]]\n"
      "type = \"pid\"\n"
      "name = \"pid\"\n"
      "kp = 0.5376 # proportional\n"
      "kd = 0.1\n"
      "ki = 12.25\n"
      "\n"
      "[[controller]]\n"
      "# weights\n"
      "type = \"lqr\"\n"
      "q = [250000.0, 3.0]  # Q\n"
      "r_weight = 1.0\n";
  ASSERT_EQ(out.substr(0, 2), "# ");
  EXPECT_EQ(out.substr(out.find('\n') + 1), expected) << out;
  const dcservo::io::Scenario s = dcservo::io::load_scenario_string(out, "tuned.toml");
  EXPECT_EQ(s.controllers[0].pid()->kp, 0.5376);
  EXPECT_EQ(s.controllers[0].pid()->ki, 12.25);
  EXPECT_EQ(s.controllers[1].lqr()->weights.q[0], 2.5e5);
}

}  // namespace

namespace {

// The tunable-gain list (tunable_gains): each entry sets its own member (no two
// entries share one), get_gains reads back what set_gains wrote, and tuned.toml
// written from the list loads back through the scenario loader to the same gains.
TEST(Tuning, EachTunableGainIsItsOwnMemberAndRoundTripsThroughToml) {
  const std::string four = kScenario + "[[controller]]\ntype = \"smc-fixed\"\nname = \"smc-fixed\"\n";
  Scenario sc = load_scenario_string(four, "s.toml");
  TuningResult r;
  for (auto& spec : sc.controllers) {
    const auto gains = tunable_gains(spec.type());
    ASSERT_FALSE(gains.empty());
    ASSERT_EQ(gains.size(), gain_bounds(spec.type()).size());
    std::vector<double> g;
    for (std::size_t i = 0; i < gains.size(); ++i) g.push_back(std::sqrt(gains[i].lower * gains[i].upper) * (1.0 + 0.01 * i));
    for (std::size_t i = 0; i < gains.size(); ++i) {  // changing gain i moves only get_gains()[i]
      ControllerSpec s = spec;
      std::vector<double> before = get_gains(s);
      before[i] = g[i];
      set_gains(s, before, sc);
      EXPECT_EQ(get_gains(s), before) << gains[i].name;
    }
    set_gains(spec, g, sc);
    EXPECT_EQ(get_gains(spec), g);
    ControllerTuning ct;
    ct.type = spec.type();
    ct.tuned.gains = g;
    r.controllers.push_back(ct);
  }
  const Scenario back = load_scenario_string(tuned_toml(four, r), "tuned.toml");
  ASSERT_EQ(back.controllers.size(), sc.controllers.size());
  for (std::size_t c = 0; c < back.controllers.size(); ++c)
    EXPECT_EQ(get_gains(back.controllers[c]), r.controllers[c].tuned.gains) << c;
}

}  // namespace
