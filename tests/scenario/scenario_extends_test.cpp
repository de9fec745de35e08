// A scenario that extends another (src/scenario/scenario_extends.cpp): the base's keys
// with the file's written over them. Checked against the same scenario written
// out in full (the known truth), through every resolved key; messages name the
// file that holds the bad key; cycles, missing bases and non-string paths are
// refused at the `extends` line; an array of bases merges in order; the
// recorded text stands alone.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/provenance.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "test_files.hpp"

namespace dcservo::io {
namespace {

namespace fs = std::filesystem;

class ScenarioExtends : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dcservo-extends-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "base");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  /// Every resolved key but the name.
  static nlohmann::json keys(const Scenario& sc) {
    nlohmann::json j = resolved_scenario_json(sc);
    j.erase("name");
    return j;
  }
  fs::path dir_;
};

const char* kBase = R"(name = "base"
duration_s = 2.0
sample_time_s = 0.001
[plant]
attachment = "disk"
resistance_ohm = 9.0
[sensor]
model = "encoder"
counts_per_rev = 1024
[reference]
type = "sine"
amplitude_rad = 1.0
[[controller]]
type = "pid"
kp = 4.0
[[controller]]
type = "lqr"
)";

TEST_F(ScenarioExtends, EqualsTheScenarioWrittenOutInFull) {
  file("base/base.toml", kBase);
  const fs::path derived = file("derived.toml", R"(extends = "base/base.toml"
name = "derived"
duration_s = 1.0
[plant]
inductance_h = 0.002
[sensor]
counts_per_rev = 4096
[[controller]]
type = "smc-fixed"
rho = 150.0
)");
  const fs::path full = file("full.toml", R"(name = "full"
duration_s = 1.0
sample_time_s = 0.001
[plant]
attachment = "disk"
resistance_ohm = 9.0
inductance_h = 0.002
[sensor]
model = "encoder"
counts_per_rev = 4096
[reference]
type = "sine"
amplitude_rad = 1.0
[[controller]]
type = "smc-fixed"
rho = 150.0
)");
  const Scenario a = load_scenario_file(derived.string());
  const Scenario b = load_scenario_file(full.string());
  EXPECT_EQ(a.name, "derived");
  ASSERT_EQ(a.controllers.size(), 1u) << "an array of tables replaces the base's whole";
  EXPECT_EQ(keys(a), keys(b));
  // The recorded text stands alone: it loads from anywhere and means the same.
  EXPECT_EQ(a.toml_text.find("extends"), std::string::npos);
  EXPECT_EQ(keys(load_scenario_string(a.toml_text, "/nowhere/copy.toml")), keys(b));
}

TEST_F(ScenarioExtends, BasesChainAndTablesMergeKeyByKey) {
  file("base/base.toml", kBase);
  file("base/middle.toml", "extends = \"base.toml\"\n[plant]\nattachment = \"none\"\n");
  const fs::path top = file("top.toml", "extends = \"base/middle.toml\"\n[plant]\nload_torque_nm = 0.001\n");
  const Scenario sc = load_scenario_file(top.string());
  EXPECT_EQ(sc.name, "base");
  EXPECT_EQ(sc.controllers.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.motor.resistance_ohm, 9.0);          // from base.toml
  EXPECT_DOUBLE_EQ(sc.motor.load_torque_nm, 0.001);        // from top.toml
  EXPECT_DOUBLE_EQ(sc.motor.inertia_kgm2, qube_servo_2_inertia_kgm2(Attachment::none));  // middle.toml
}

TEST_F(ScenarioExtends, AnArrayOfBasesMergesInTheOrderWritten) {
  file("base/base.toml", kBase);
  file("base/controllers.toml", "[[controller]]\ntype = \"smc-adaptive\"\nname = \"only\"\n[plant]\nresistance_ohm = 7.0\n");
  const fs::path derived = file("derived.toml", "extends = [\"base/base.toml\", \"base/controllers.toml\"]\n");
  const Scenario sc = load_scenario_file(derived.string());
  ASSERT_EQ(sc.controllers.size(), 1u);
  EXPECT_EQ(sc.controllers[0].name, "only");
  EXPECT_DOUBLE_EQ(sc.motor.resistance_ohm, 7.0);  // the later base wins
  EXPECT_EQ(sc.sensor.encoder.counts_per_rev, 1024);  // the earlier base's keys stay
  const fs::path reversed = file("reversed.toml", "extends = [\"base/controllers.toml\", \"base/base.toml\"]\n");
  const Scenario r = load_scenario_file(reversed.string());
  EXPECT_EQ(r.controllers.size(), 2u);
  EXPECT_DOUBLE_EQ(r.motor.resistance_ohm, 9.0);
}

TEST_F(ScenarioExtends, ACommonBaseIsMergedOnceAtItsFirstPlace) {
  // da extends db and dc, which both extend dd: dc must not put back dd's R over db's.
  file("dd.toml", "[plant]\nresistance_ohm = 9.0\ninductance_h = 0.002\n[[controller]]\ntype = \"pid\"\n");
  file("db.toml", "extends = \"dd.toml\"\n[plant]\nresistance_ohm = 7.0\n");
  file("dc.toml", "extends = \"dd.toml\"\n[plant]\ninductance_h = 0.003\n");
  const Scenario sc = load_scenario_file(file("da.toml", "extends = [\"db.toml\", \"dc.toml\"]\n").string());
  EXPECT_DOUBLE_EQ(sc.motor.resistance_ohm, 7.0);
  EXPECT_DOUBLE_EQ(sc.motor.inductance_h, 0.003);
}

TEST_F(ScenarioExtends, AnInlineTableReplacesTheBasesTable) {
  file("base/base.toml", kBase);
  const fs::path step = file("step.toml", "extends = \"base/base.toml\"\nreference = { type = \"step\", amplitude_rad = 0.5 }\n");
  const Scenario sc = load_scenario_file(step.string());
  EXPECT_EQ(sc.reference_type, ReferenceKind::step);
  EXPECT_DOUBLE_EQ(sc.reference.component(0).height_rad, 0.5);
  // Written as a table, the keys merge: the sine's amplitude_rad stays and is refused for a ramp.
  const fs::path merged = file("merged.toml", "extends = \"base/base.toml\"\n[reference]\ntype = \"ramp\"\n");
  EXPECT_THROW((void)load_scenario_file(merged.string()), ConfigError);
}

TEST_F(ScenarioExtends, TextThatMustStandAloneRefusesExtends) {
  file("base/base.toml", kBase);
  try {
    (void)load_scenario_string("\nextends = \"base/base.toml\"\n", (dir_ / "x.toml").string(), ExtendsPolicy::refuse);
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "extends");
    EXPECT_EQ(e.line(), 2);
  }
  try {
    (void)load_scenario_string("extend = \"base/base.toml\"\n", (dir_ / "y.toml").string());
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("extends"), std::string::npos) << "a typo gets the suggestion: " << e.what();
  }
}

TEST_F(ScenarioExtends, EightLevelsLoadANinthIsRefused) {
  file("f0.toml", kBase);
  for (int n = 1; n <= 9; ++n)
    file("f" + std::to_string(n) + ".toml", "extends = \"f" + std::to_string(n - 1) + ".toml\"\n");
  EXPECT_NO_THROW((void)load_scenario_file((dir_ / "f8.toml").string()));
  EXPECT_THROW((void)load_scenario_file((dir_ / "f9.toml").string()), ConfigError);
}

TEST_F(ScenarioExtends, AKeyOfTheBaseIsReportedInTheBaseFile) {
  file("base/bad.toml", "duration_s = 1.0\n[plant]\nresistence_ohm = 9.0\n");
  const fs::path derived = file("derived.toml", "extends = \"base/bad.toml\"\n[[controller]]\ntype = \"pid\"\n");
  try {
    (void)load_scenario_file(derived.string());
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(e.file().find("bad.toml"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_EQ(e.key(), "plant.resistence_ohm") << e.what();
  }
  // A value of the derived file that does not fit the base's keys names the derived file.
  file("base/base.toml", kBase);
  const fs::path wrong = file("wrong.toml", "extends = \"base/base.toml\"\n\n[reference]\ntype = \"ramp\"\n");
  try {
    (void)load_scenario_file(wrong.string());
    FAIL() << "a ramp with the base's sine amplitude loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(e.file().find("base.toml"), std::string::npos) << "amplitude_rad is written in the base: " << e.what();
    EXPECT_EQ(e.key(), "reference.amplitude_rad") << e.what();
  }
}

TEST_F(ScenarioExtends, BadExtendsIsRefusedAtItsLine) {
  const auto expect_refused = [](const fs::path& p, const std::string& part) {
    try {
      (void)load_scenario_file(p.string());
      ADD_FAILURE() << p << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "extends") << e.what();
      EXPECT_EQ(e.line(), 2) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_refused(file("missing.toml", "# a comment\nextends = \"base/none.toml\"\n"), "none.toml");
  expect_refused(file("number.toml", "\nextends = 3\n"), "expected a string");
  expect_refused(file("empty.toml", "\nextends = \"\"\n"), "must not be empty");
  expect_refused(file("none.toml", "\nextends = []\n"), "must not be empty");
  expect_refused(file("mixed.toml", "\nextends = [\"base/none.toml\", 1]\n"), "none.toml");
  file("a.toml", "\nextends = \"b.toml\"\n");
  file("b.toml", "\nextends = \"a.toml\"\n");
  expect_refused(dir_ / "a.toml", "cycle");
  expect_refused(file("self.toml", "\nextends = \"self.toml\"\n"), "cycle");
  expect_refused(dir_ / "a.toml", "a.toml → b.toml → a.toml");
}

TEST_F(ScenarioExtends, TheCliRefusesABadBaseWithStatusTwoAndWritesNothing) {
  file("base/bad.toml", "[plant]\nresistance_ohm = -1.0\n");
  for (const char* text : {"extends = \"base/none.toml\"\n", "extends = \"base/bad.toml\"\n[[controller]]\ntype = \"pid\"\n"}) {
    const fs::path sc = file("derived.toml", text);
    const auto r = test::run_cli("run \"" + sc.string() + "\" --out \"" + (dir_ / "out").string() + "\"", dir_);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(".toml:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << text;
  }
}

}  // namespace
}  // namespace dcservo::io
