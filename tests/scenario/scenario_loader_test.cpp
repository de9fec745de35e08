// Tests of the scenario loader (dcservo/scenario/scenario.hpp): every class of bad
// input gives one ConfigError naming file, line and key with a clear problem,
// and a valid file resolves into the core's parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario.hpp"

namespace dcservo::io {
namespace {

constexpr const char* kFile = "bad.toml";

struct Expected {
  int line;
  std::string key;
  std::string problem_part;  // a piece of the problem text
};

void expect_error(const std::string& toml, const Expected& want) {
  try {
    (void)load_scenario_string(toml, kFile);
    ADD_FAILURE() << "loaded without error:\n" << toml;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), kFile) << what;
    EXPECT_EQ(e.line(), want.line) << what;
    EXPECT_EQ(e.key(), want.key) << what;
    EXPECT_NE(what.find(std::string(kFile) + ":" + std::to_string(want.line) + ":"), std::string::npos) << what;
    if (!want.key.empty()) {
      EXPECT_NE(what.find("key '" + want.key + "'"), std::string::npos) << what;
    }
    EXPECT_NE(what.find(want.problem_part), std::string::npos) << "expected '" << want.problem_part << "' in: " << what;
  }
}

const std::string kPid = "[[controller]]\ntype = \"pid\"\n";

TEST(ScenarioLoader, SyntaxError) {
  expect_error("duration_s = 1.0\nsample_time_s = 0.001 0.002\n" + kPid, {2, "", "TOML syntax error"});
}

TEST(ScenarioLoader, UnknownKeyListsTheKnownOnes) {
  expect_error("duration_s = 1.0\n\nspeed = 3.0\n" + kPid, {3, "speed", "unknown key (known here: name, duration_s"});
  expect_error("[plant]\nresistance = 8.4\n" + kPid, {2, "plant.resistance", "unknown key"});
  expect_error("[sensor]\nmodel = \"ideal\"\ncpr = 1\n" + kPid, {3, "sensor.cpr", "unknown key"});
  expect_error(kPid + "kpp = 1.0\n", {3, "controller.kpp", "unknown key"});
}

TEST(ScenarioLoader, KeyThatDoesNotApplyToTheControllerType) {
  expect_error(kPid + "rho = 200.0\n", {3, "controller.rho", "does not apply to controller type 'pid' (applies to: smc-fixed)"});
  expect_error("[[controller]]\ntype = \"lqr\"\nkp = 1.0\n", {3, "controller.kp", "does not apply to controller type 'lqr'"});
  expect_error("[[controller]]\ntype = \"smc-fixed\"\nq = [1.0, 2.0]\n", {3, "controller.q", "does not apply"});
  expect_error(kPid + "[controller.estimator]\nb_min = 1.0\n", {3, "controller.estimator", "does not apply to controller type 'pid'"});
}

TEST(ScenarioLoader, WrongType) {
  expect_error("duration_s = \"long\"\n" + kPid, {1, "duration_s", "expected a number, got a string"});
  expect_error("[sensor]\nmodel = \"encoder\"\ncounts_per_rev = 2.5\n" + kPid, {3, "sensor.counts_per_rev", "expected an integer, got a float"});
  expect_error("[plant]\nattachment = 1\n" + kPid, {2, "plant.attachment", "expected a string, got an integer"});
  expect_error(kPid + "anti_windup = 1\n", {3, "controller.anti_windup", "expected true or false"});
  expect_error("[[controller]]\ntype = \"lqr\"\nq = 1000.0\n", {3, "controller.q", "expected an array of two numbers"});
  expect_error("plant = 3\n" + kPid, {1, "plant", "expected a table"});
}

TEST(ScenarioLoader, NotFinite) {
  expect_error("duration_s = nan\n" + kPid, {1, "duration_s", "is not finite"});
  expect_error("[plant]\ninductance_h = inf\n" + kPid, {2, "plant.inductance_h", "is not finite"});
  expect_error("[[controller]]\ntype = \"lqr\"\nq = [1000.0, -inf]\n", {3, "controller.q", "is not finite"});
}

TEST(ScenarioLoader, OutOfRangeNamesTheAllowedRange) {
  expect_error("duration_s = -1.0\n" + kPid, {1, "duration_s", "value -1 out of range (allowed: number in (0, 1000000])"});
  expect_error("duration_s = 0\n" + kPid, {1, "duration_s", "out of range"});
  expect_error("[plant]\ninductance_h = 0.0\n" + kPid, {2, "plant.inductance_h", "out of range (allowed: number in (0, inf))"});
  expect_error("[plant]\nresistance_ohm = -8.4\n" + kPid, {2, "plant.resistance_ohm", "out of range"});
  expect_error("[sensor]\nmodel = \"encoder\"\ncounts_per_rev = 0\n" + kPid, {3, "sensor.counts_per_rev", "out of range"});
  expect_error("[plant]\nattachment = \"flywheel\"\n" + kPid, {2, "plant.attachment", "'flywheel' is not allowed (allowed: one of: none, disk)"});
  expect_error("[[controller]]\ntype = \"fuzzy\"\n", {2, "controller.type", "one of: smc-fixed, smc-adaptive, pid, lqr"});
  expect_error("[[controller]]\ntype = \"lqr\"\nr_weight = 0.0\n", {3, "controller.r_weight", "out of range"});
  expect_error("duration_s = 0.0005\n" + kPid, {1, "duration_s", "shorter than one sample"});
}

// (R/L)·Ts/substeps above 2.5 is refused, and the message says which substeps would work.
TEST(ScenarioLoader, UnstableSubstepsSayWhichWouldWork) {
  const std::string rk4 = "integrator = \"rk4\"\n";
  expect_error("substeps = 2\n" + rk4 + kPid, {1, "substeps", "RK4 would be unstable: r·Ts/substeps = 3.62"});
  expect_error("substeps = 2\n" + rk4 + kPid, {1, "substeps", "(allowed: substeps ≥ 3)"});
  // A small inductance needs many substeps: R/L = 8.4e6, Ts = 1 ms → ≥ 3360.
  expect_error("substeps = 10\n" + rk4 + "[plant]\ninductance_h = 1e-6\n" + kPid, {1, "substeps", "substeps ≥ 3360"});
  // A schedule that changes nothing electrical keeps a valid file valid.
  EXPECT_NO_THROW((void)load_scenario_string("substeps = 3\n" + rk4 + "[[plant.schedule]]\nat_s = 1.0\nattachment = \"disk\"\n" + kPid, kFile));
}

// Smooth Coulomb friction is stiff at rest: its rate τ_c/(J ω_ε) counts too.
// The exact ZOH integrator has no step limit on a piecewise-linear plant
// (stick-slip friction included), but falls back to RK4 (and its limit) with
// smooth Coulomb friction.
TEST(ScenarioLoader, StabilityCheckFollowsTheIntegrator) {
  const std::string coulomb = "[plant]\ncoulomb_friction_nm = 1e-3\nfriction_model = \"smooth\"\n";
  const std::string stick_slip = "[plant]\ncoulomb_friction_nm = 1e-3\n";
  EXPECT_NO_THROW((void)load_scenario_string("substeps = 1\n" + stick_slip + kPid, kFile));
  EXPECT_NO_THROW((void)load_scenario_string("substeps = 1\nintegrator = \"exact-zoh\"\n" + stick_slip + kPid, kFile));
  expect_error("substeps = 10\n" + coulomb + kPid, {1, "substeps", "substeps ≥ 86"});
  EXPECT_NO_THROW((void)load_scenario_string("substeps = 1\nintegrator = \"exact-zoh\"\n" + kPid, kFile));
  expect_error("substeps = 1\nintegrator = \"exact-zoh\"\n" + coulomb + kPid, {1, "substeps", "RK4 would be unstable"});
  expect_error("integrator = \"euler\"\n" + kPid, {1, "integrator", "one of: auto, exact-zoh, rk4"});
  // substeps = "auto": the smallest count the limit accepts (86 here), the default 10 otherwise.
  const auto automatic = load_scenario_string("substeps = \"auto\"\n" + coulomb + kPid, kFile);
  EXPECT_EQ(automatic.substeps, 86);
  EXPECT_EQ(automatic.integrator, dcservo::Integrator::rk4);
  EXPECT_EQ(load_scenario_string("substeps = \"auto\"\n" + kPid, kFile).substeps, 3);  // R/L·Ts = 7.24
  EXPECT_EQ(load_scenario_string(kPid, kFile).substeps, 10);
  expect_error("substeps = \"many\"\n" + kPid, {1, "substeps", "or \"auto\""});
}

// The default "auto" takes exact ZOH where the plant is linear over the sample
// (τ_c = 0, no jitter), RK4 elsewhere, and checks RK4's step limit then only.
TEST(ScenarioLoader, AutoIntegratorIsExactZohWhereThePlantIsLinear) {
  using dcservo::Integrator;
  const std::string coulomb = "[plant]\ncoulomb_friction_nm = 1e-3\nfriction_model = \"smooth\"\n";
  EXPECT_EQ(load_scenario_string(kPid, kFile).integrator, Integrator::exact_zoh);
  EXPECT_EQ(load_scenario_string("[plant]\ncoulomb_friction_nm = 1e-3\n" + kPid, kFile).integrator, Integrator::exact_zoh);
  EXPECT_EQ(load_scenario_string("[plant]\ncoulomb_friction_nm = 1e-3\nstatic_friction_nm = 2e-3\n" + kPid, kFile).integrator,
            Integrator::exact_zoh);
  expect_error("[plant]\ncoulomb_friction_nm = 1e-3\nstatic_friction_nm = 5e-4\n" + kPid, {1, "plant", "static friction"});
  EXPECT_EQ(load_scenario_string("substeps = 1\n" + kPid, kFile).integrator, Integrator::exact_zoh);
  EXPECT_EQ(load_scenario_string("substeps = 100\n" + coulomb + kPid, kFile).integrator, Integrator::rk4);
  EXPECT_EQ(load_scenario_string("[sensor]\njitter_s = 1e-5\n" + kPid, kFile).integrator, Integrator::rk4);
  expect_error("substeps = 1\n[sensor]\njitter_s = 1e-5\n" + kPid, {1, "substeps", "RK4 would be unstable"});
  // τ_c only after a change: exact ZOH, RK4 (and its limit) while τ_c > 0.
  const auto later = load_scenario_string(
      "substeps = 100\n[[plant.schedule]]\nat_s = 0.5\ncoulomb_friction_nm = 1e-3\n" + kPid, kFile);
  EXPECT_EQ(later.integrator, Integrator::exact_zoh);
  EXPECT_EQ(load_scenario_string("integrator = \"rk4\"\n" + kPid, kFile).integrator, Integrator::rk4);
}

TEST(ScenarioLoader, MissingControllerTypeOrController) {
  expect_error("duration_s = 1.0\n\n[[controller]]\nkp = 1.0\n", {3, "controller.type", "missing (allowed: one of:"});
  expect_error("duration_s = 1.0\n", {1, "controller", "no [[controller]] table"});
}

TEST(ScenarioLoader, DuplicateControllerNames) {
  expect_error(kPid + "name = \"a\"\n[[controller]]\ntype = \"lqr\"\nname = \"a\"\n",
               {6, "controller.name", "'a' is used by another controller"});
  // Unnamed controllers of the same type get distinct default names.
  const Scenario sc = load_scenario_string(kPid + kPid + kPid, kFile);
  ASSERT_EQ(sc.controllers.size(), 3u);
  EXPECT_EQ(sc.controllers[0].name, "pid");
  EXPECT_EQ(sc.controllers[1].name, "pid-2");
  EXPECT_EQ(sc.controllers[2].name, "pid-3");
}

TEST(ScenarioLoader, ScheduleErrors) {
  expect_error("duration_s = 2.0\n[[plant.schedule]]\nattachment = \"disk\"\n" + kPid, {2, "plant.schedule.at_s", "missing"});
  expect_error("duration_s = 2.0\n[[plant.schedule]]\nat_s = 5.0\n" + kPid, {3, "plant.schedule.at_s", "beyond duration_s"});
  expect_error("[[plant.schedule]]\nat_s = 1.0\nmass = 2.0\n" + kPid, {3, "plant.schedule.mass", "unknown key"});
}

TEST(ScenarioLoader, FileThatCannotBeOpened) {
  try {
    (void)load_scenario_file("/nonexistent/dir/scenario.toml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/scenario.toml");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// The file name in messages is the path given to load_scenario_file.
TEST(ScenarioLoader, FileMessagesNameThePath) {
  const std::string path = std::string(DCSERVO_BINARY_DIR) + "/scenario_loader_test_bad.toml";
  {
    std::ofstream out(path);
    out << "name = \"x\"\n[plant]\ninductance_h = -1.0\n" << kPid;
  }
  try {
    (void)load_scenario_file(path);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":3:", 0), 0u) << e.what();
    EXPECT_EQ(e.key(), "plant.inductance_h");
  }
}

// A valid file resolves into the core's parameter types with docs/model.md's meaning.
TEST(ScenarioLoader, ValidFileResolves) {
  const std::string toml = R"(
name = "mixed"
duration_s = 2.0
[plant]
attachment = "disk"
viscous_friction_nm_s_per_rad = 1e-5
[[plant.schedule]]
at_s = 1.0
attachment = "none"
load_torque_nm = 0.001
[sensor]
model = "encoder"
counts_per_rev = 4096
[reference]
type = "sine"
amplitude_rad = 0.5
frequency_hz = 1.0
[[reference.add]]
type = "ramp"
slope_rad_per_s = 0.25
[[controller]]
type = "pid"
kp = 4.0
anti_windup = true
[[controller]]
type = "lqr"
name = "lqr-default"
)";
  const Scenario sc = load_scenario_string(toml, kFile);
  EXPECT_EQ(sc.name, "mixed");
  EXPECT_DOUBLE_EQ(sc.duration_s, 2.0);
  EXPECT_EQ(sc.attachment, Attachment::disk);
  EXPECT_DOUBLE_EQ(sc.motor.inertia_kgm2, qube_servo_2_inertia_kgm2(Attachment::disk));
  EXPECT_DOUBLE_EQ(sc.motor.viscous_friction_nm_s_per_rad, 1e-5);
  ASSERT_EQ(sc.schedule.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.schedule[0].at_s, 1.0);
  EXPECT_DOUBLE_EQ(sc.schedule[0].parameters.inertia_kgm2, qube_servo_2_inertia_kgm2(Attachment::none));
  EXPECT_DOUBLE_EQ(sc.schedule[0].parameters.load_torque_nm, 0.001);
  EXPECT_DOUBLE_EQ(sc.schedule[0].parameters.viscous_friction_nm_s_per_rad, 1e-5);  // carried over
  EXPECT_EQ(sc.sensor.model, SensorModel::encoder);
  EXPECT_EQ(sc.sensor.encoder.counts_per_rev, 4096);
  ASSERT_EQ(sc.reference.size(), 2);
  const auto r = sc.reference.evaluate(0.25);  // sin(π/2) = 1
  EXPECT_NEAR(r.angle_rad, 0.5 + 0.25 * 0.25, 1e-12);
  ASSERT_EQ(sc.controllers.size(), 2u);
  EXPECT_EQ(sc.controllers[0].type(), ControllerType::pid);
  EXPECT_DOUBLE_EQ(sc.controllers[0].pid()->kp, 4.0);
  EXPECT_DOUBLE_EQ(sc.controllers[0].pid()->ki, 10.0);
  EXPECT_TRUE(sc.controllers[0].pid()->anti_windup);
  EXPECT_EQ(sc.controllers[1].name, "lqr-default");
  // LQR designed on the scenario's nominal plant (docs/model.md §8: the preset with the file's overrides,
  // here b = 1e-5, without attachment or schedule); k₁ = −√q₁ whatever the plant.
  EXPECT_NEAR(sc.controllers[1].lqr()->gains.gain[0], -31.62, 0.005);
  EXPECT_NEAR(sc.controllers[1].lqr()->gains.nominal_a_per_s, sc.nominal.first_order_a_per_s(), 1e-9);
  EXPECT_GT(sc.nominal.first_order_a_per_s(), qube_servo_2<double>().first_order_a_per_s());  // b adds to A
  EXPECT_NO_THROW(validate(sc));
}

// Checking is pure and the derived values are resolved once: a load solves the
// Riccati equation once per LQR controller (not again in validate()), and
// validate() solves nothing; resolve() after editing the weights gives the new K.
TEST(ScenarioLoader, RiccatiIsSolvedOncePerLoad) {
  const std::string text =
      "[[controller]]\ntype = \"lqr\"\nname = \"a\"\n"
      "[[controller]]\ntype = \"lqr\"\nname = \"b\"\nq = [400.0, 1.0]\n"
      "[[controller]]\ntype = \"pid\"\n";
  const std::uint64_t before = riccati_solves();
  Scenario sc = load_scenario_string(text, "once.toml");
  EXPECT_EQ(riccati_solves() - before, 2u) << "one solve per LQR controller per load";
  EXPECT_NEAR(sc.controllers[0].lqr()->gains.gain[0], -std::sqrt(1000.0), 1e-6);  // k₁ = −√q₁
  EXPECT_NEAR(sc.controllers[1].lqr()->gains.gain[0], -20.0, 1e-6);
  const std::uint64_t loaded = riccati_solves();
  validate(sc);
  EXPECT_EQ(riccati_solves(), loaded) << "validate() checks, it solves nothing";
  sc.controllers[1].lqr()->weights.q[0] = 900.0;
  resolve(sc);
  EXPECT_EQ(riccati_solves() - loaded, 2u);
  EXPECT_NEAR(sc.controllers[1].lqr()->gains.gain[0], -30.0, 1e-6);
}

TEST(ScenarioLoader, PaperCasesLoad) {
  for (const char* id : {"1-1", "1-2", "2-1", "2-2"}) {
    const Scenario sc =
        load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/case-" + id + ".toml");
    EXPECT_EQ(sc.controllers.size(), 4u) << id;
    EXPECT_DOUBLE_EQ(sc.duration_s, 10.0);
    EXPECT_DOUBLE_EQ(sc.sample_time_s, 1e-3);
    EXPECT_EQ(sc.sensor.model, SensorModel::ideal);
    EXPECT_EQ(sc.attachment, id[2] == '2' ? Attachment::disk : Attachment::none) << id;
  }
}

}  // namespace
}  // namespace dcservo::io

namespace dcservo::io {
namespace {

// Every scenario the repository ships loads (sweep files, which name a
// `scenario =` of their own, are the sweep tests' concern).
TEST(ShippedScenarios, EveryOneLoads) {
  namespace fs = std::filesystem;
  int loaded = 0;
  for (const char* folder : {"scenarios/paper", "scenarios/robust", "scenarios/sweeps", "scenarios/boards", "examples"})
    for (const auto& e : fs::directory_iterator(fs::path(DCSERVO_SOURCE_DIR) / folder)) {
      if (e.path().extension() != ".toml") continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (text.find("\nscenario = ") != std::string::npos || text.rfind("scenario = ", 0) == 0) continue;
      EXPECT_NO_THROW((void)load_scenario_file(e.path().string())) << e.path();
      ++loaded;
    }
  EXPECT_GE(loaded, 19);
}

}  // namespace
}  // namespace dcservo::io
