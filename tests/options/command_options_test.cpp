// Tests of the commands' options from field lists (dcservo/options/command_options.hpp):
// `--help` of identify, tune and excite lists exactly the field lists' options
// (name, meaning, allowed range, default) besides the few CLI-only ones; each
// value that crashed, hung or was silently misread before (NaN, ±inf, out of
// range, a misspelt signal, a renamed option) is refused with exit status 2, the
// option's name and its allowed values, before anything is written; the
// checks themselves (NaN never, inf only at a closed infinite end).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <set>
#include <string>

#include "dcservo/options/command_options.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/lab/tuning.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo;
using namespace dcservo::io;

const char* kScenario = R"(name = "options"
duration_s = 0.5
[plant]
attachment = "disk"
[reference]
type = "sine"
[[controller]]
type = "pid"
)";

class CommandOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::fresh_test_folder("command_options_test");
    std::ofstream(dir_ / "s.toml") << kScenario;
  }
  test::CliResult run(const std::string& args) const { return test::run_cli(args, dir_); }
  std::string scenario() const { return "\"" + (dir_ / "s.toml").string() + "\""; }
  std::string out() const { return "\"" + (dir_ / "out").string() + "\""; }
  /// A small log to identify, written by excite.
  std::string log() const {
    const auto r = run("excite " + scenario() + " --duration-s 1 --out \"" + (dir_ / "ex").string() + "\" --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    return "\"" + (dir_ / "ex" / "log.csv").string() + "\"";
  }
  /// Exit 2, the option named with its allowed values, nothing written.
  void expect_refused(const std::string& args, const std::string& option, const std::string& allowed) const {
    const auto r = run(args + " --out " + out());
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("key '" + option + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(allowed), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
  fs::path dir_;
};

TEST_F(CommandOptionsTest, HelpListsExactlyTheFieldListsOptions) {
  const std::set<std::string> cli_only = {"--help",     "--out",    "--python",      "--quiet",   "--no-plots",
                                          "--against",  "--hardware", "--listen", "--no-realtime", "--lockstep",
                                          "--force",    "--scenario", "--duty-column", "--controller", "--key"};
  for (const auto& c : command_options()) {
    const auto r = run(std::string(c.command) + " --help");
    ASSERT_EQ(r.status, 0) << c.command;
    std::set<std::string> listed;  // the option names at the start of a help line
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      const auto start = line.find_first_not_of(' ');
      if (start == std::string::npos || line[start] != '-') continue;
      const std::string token = line.substr(start, line.find(' ', start) - start);
      std::istringstream parts(token);
      for (std::string part; std::getline(parts, part, ',');)
        if (part.rfind("--", 0) == 0) listed.insert(part.substr(0, part.find_first_of("={[")));
    }
    std::set<std::string> expected = cli_only;
    for (const auto& o : c.options) {
      const std::string name = option_name(o.key, Spelling::cli);
      expected.insert(name);
      const auto at = r.out.find(name + " ");
      ASSERT_NE(at, std::string::npos) << c.command << " --help lacks " << name << "\n" << r.out;
      const std::string rest = r.out.substr(at, 400);
      EXPECT_NE(rest.find("=" + o.default_value), std::string::npos) << name << " default " << o.default_value;
      EXPECT_NE(rest.find(o.meaning), std::string::npos) << name;
      EXPECT_NE(rest.find("(allowed: " + o.allowed + ")"), std::string::npos) << name << "\n" << rest;
    }
    for (const auto& name : listed)
      EXPECT_TRUE(expected.count(name)) << c.command << " --help has " << name << ", which no field list describes";
    for (const auto& r2 : c.renamed)
      EXPECT_EQ(r.out.find(option_name(r2.old_key, Spelling::cli) + " "), std::string::npos) << "hidden";
  }
}

TEST_F(CommandOptionsTest, IdentifyRefusesNanHoldoutAndBadResistance) {
  const std::string l = log();
  expect_refused("identify " + l + " --holdout-fraction nan", "--holdout-fraction", "[0.05, 0.6]");
  expect_refused("identify " + l + " --holdout-fraction 1.5", "--holdout-fraction", "[0.05, 0.6]");
  expect_refused("identify " + l + " --resistance-ohm 0", "--resistance-ohm", "(0, inf)");
  expect_refused("identify " + l + " --resistance-ohm nan", "--resistance-ohm", "(0, inf)");
  expect_refused("identify " + l + " --inductance-h inf", "--inductance-h", "[0, inf)");
}

TEST_F(CommandOptionsTest, TuneRefusesNanWeightNanSaturationAndZeroEvaluations) {
  expect_refused("tune " + scenario() + " --energy-weight nan", "--energy-weight", "[0, inf)");
  expect_refused("tune " + scenario() + " --energy-weight -1", "--energy-weight", "[0, inf)");
  expect_refused("tune " + scenario() + " --max-saturation nan", "--max-saturation", "[0, 1]");
  expect_refused("tune " + scenario() + " --global-evaluations-per-gain 0", "--global-evaluations-per-gain",
                 "integer in [1, 100000]");
}

TEST_F(CommandOptionsTest, RenamedOptionNamesTheNewOne) {
  expect_refused("tune " + scenario() + " --global-evaluations 3", "--global-evaluations",
                 "'--global-evaluations-per-gain'");
  expect_refused("tune " + scenario() + " --local-evaluations 3", "--local-evaluations",
                 "'--local-evaluations-per-gain'");
}

TEST_F(CommandOptionsTest, ExciteRefusesAMisspeltSignalWithTheClosestWord) {
  expect_refused("excite " + scenario() + " --signal multisne", "--signal", "did you mean 'multisine'?");
  expect_refused("excite " + scenario() + " --duration-s inf", "--duration-s", "(0, inf)");
  expect_refused("excite " + scenario() + " --multisine-min-hz 30 --multisine-max-hz 20", "--multisine-max-hz",
                 "--multisine-min-hz < --multisine-max-hz");
  const auto r = run("excite " + scenario() + " --signal multisine --duration-s 1 --quiet --out " + out());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(test::read(dir_ / "out" / "truth.json").find("\"signal\": \"multisine\""), std::string::npos);
}

TEST_F(CommandOptionsTest, DocsAreTheFieldListsReference) {
  const auto r = run("keys --options");
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out, test::read(fs::path(DCSERVO_SOURCE_DIR) / "docs" / "command-options.md"))
      << "docs/command-options.md is out of date; regenerate it with: build/dcservo keys --options > docs/command-options.md";
}

TEST(CommandOptions, NanIsNeverAllowedAndInfOnlyAtAClosedInfiniteEnd) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  TuningOptions t;
  t.energy_weight = nan;
  EXPECT_THROW(require_options(t, "tune", Spelling::python), ConfigError);
  t.energy_weight = inf;
  EXPECT_THROW(require_options(t, "tune", Spelling::python), ConfigError);
  t.energy_weight = 0.0;
  EXPECT_NO_THROW(require_options(t, "tune", Spelling::python));
  EXPECT_FALSE(ranges::positive.contains(inf));
  EXPECT_TRUE(ranges::positive_or_inf.contains(inf));
  EXPECT_FALSE(ranges::positive_or_inf.contains(nan));
  try {
    IdentifyOptions o;
    o.constants.resistance_ohm = -1.0;
    require_options(o, "identify", Spelling::python);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "resistance_ohm");
    EXPECT_EQ(std::string(e.what()), "identify: key 'resistance_ohm': = -1 ohm (allowed: number in (0, inf))");
  }
}

TEST(CommandOptions, TheLibraryRefusesWhatTheEdgesRefuse) {
  TuningOptions t;
  t.global_evaluations_per_gain = 0;  // NLopt reads 0 as "no limit": tune would not return
  EXPECT_THROW((void)tune({}, t), ConfigError);
  IdentificationOptions i;
  i.holdout_fraction = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)identify(MotorLog{}, i), ConfigError);
}

TEST(CommandOptions, EveryOptionIsDescribedOnceWithItsDefault) {
  for (const auto& c : command_options()) {
    std::set<std::string> keys;
    for (const auto& o : c.options) {
      EXPECT_TRUE(keys.insert(o.key).second) << c.command << " lists " << o.key << " twice";
      EXPECT_FALSE(o.meaning.empty()) << o.key;
      EXPECT_FALSE(o.default_value.empty()) << o.key;
    }
    for (const auto& r : c.renamed) EXPECT_TRUE(keys.count(std::string(r.new_key))) << r.new_key;
  }
  EXPECT_EQ(options_of("identify").options.front().default_value, "2048");
  EXPECT_EQ(options_of("excite").options.front().default_value, "prbs");
}

}  // namespace
