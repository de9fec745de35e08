// Provenance (provenance.hpp): every schema key resolved with the value that
// ran, the integrator that ran, the duration actually run, version and revision.
#include "dcservo/os/provenance.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <array>

#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario_schema.hpp"

namespace {

using namespace dcservo::io;

constexpr const char* kScenario = R"(
name = "provenance test"
duration_s = 0.05
substeps = 40
[plant]
attachment = "disk"
coulomb_friction_nm = 0.001
friction_model = "smooth"
[[plant.schedule]]
at_s = 0.02
load_torque_nm = 0.01
[reference]
type = "sine"
amplitude_rad = 0.5
[[controller]]
type = "pid"
kp = 7.0
[[controller]]
type = "smc-adaptive"
[controller.estimator]
method = "robust"
)";

std::size_t keys_in(std::string_view section) {
  std::size_t n = 0;
  for (const auto& s : scenario_schema()) n += s.section == section;
  return n;
}

TEST(Provenance, ResolvedScenarioHasEverySchemaKeyWithTheValueThatRan) {
  const Scenario sc = load_scenario_string(kScenario, "test.toml");
  const auto j = resolved_scenario_json(sc);
  // Every key of the plain sections, the file's value where given, else the schema default.
  for (const auto& s : scenario_schema()) {
    if (s.section == "" || s.section == "plant" || s.section == "sensor" || s.section == "reference") {
      const auto& sec = s.section.empty() ? j : j.at(std::string(s.section));
      EXPECT_TRUE(sec.contains(std::string(s.key))) << s.section << "." << s.key;
    }
  }
  EXPECT_EQ(j["plant"]["attachment"], "disk");
  EXPECT_EQ(j["plant"]["resistance_ohm"], sc.motor.resistance_ohm);
  EXPECT_EQ(j["plant"]["coulomb_friction_nm"], 0.001);
  EXPECT_EQ(j["duration_s"], sc.duration_s);
  EXPECT_EQ(j["substeps"], sc.substeps);
  EXPECT_EQ(j["reference"]["amplitude_rad"], 0.5);
  EXPECT_EQ(j["sensor"]["model"], "ideal");
  ASSERT_EQ(j["plant"]["schedule"].size(), 1u);
  EXPECT_EQ(j["plant"]["schedule"][0]["load_torque_nm"], 0.01);
  EXPECT_TRUE(j["plant"]["schedule"][0]["voltage_limit_v"].is_null()) << "unset schedule keys stay unchanged (null)";
  EXPECT_EQ(j["reference"]["add"].size(), 0u);
  // Controllers: their own keys only, the loader's names, the estimator per method.
  ASSERT_EQ(j["controller"].size(), 2u);
  const auto& pid = j["controller"][0];
  EXPECT_EQ(pid["name"], "pid");
  EXPECT_EQ(pid["kp"], 7.0);
  EXPECT_EQ(pid["ki"], sc.controllers[0].pid()->ki);
  EXPECT_FALSE(pid.contains("rho")) << "a key that does not apply to PID";
  EXPECT_FALSE(pid.contains("estimator"));
  const auto& smc = j["controller"][1];
  EXPECT_EQ(smc["c"], sc.controllers[1].smc()->c);
  EXPECT_EQ(smc["estimator"]["method"], "robust");
  EXPECT_EQ(smc["estimator"]["directional_forgetting"], sc.controllers[1].smc()->estimator.robust.directional_forgetting);
  EXPECT_EQ(smc["estimator"]["b_max"], "inf");
  // The keys that apply by the field lists' selector words: the type's, and
  // reaching_time_s only with reaching = "aware" (here "paper").
  EXPECT_FALSE(smc.contains("reaching_time_s"));
  std::size_t applicable = 0;
  for (const auto& s : scenario_schema())
    if (s.section == "controller" && (s.applies_to.empty() || s.applies_to.find("smc-adaptive") != std::string_view::npos))
      ++applicable;
  EXPECT_EQ(smc.size(), applicable) << "every applicable controller key but reaching_time_s, plus the estimator";
  // The robust method's keys, and none of the paper RLS's.
  for (const auto& s : scenario_schema())
    if (s.section == "controller.estimator") {
      const bool robust_only = s.applies_to.find("method=robust") != std::string_view::npos;
      const bool paper_only = s.applies_to.find("method=paper") != std::string_view::npos;
      if (robust_only) EXPECT_TRUE(smc["estimator"].contains(std::string(s.key))) << s.key;
      if (paper_only && s.key != "initial_estimate") EXPECT_FALSE(smc["estimator"].contains(std::string(s.key))) << s.key;
    }
  EXPECT_FALSE(smc["estimator"].contains("forgetting"));
  EXPECT_FALSE(smc["estimator"].contains("covariance_max"));
  EXPECT_LE(smc["estimator"].size(), keys_in("controller.estimator"));
}

// The estimator's keys by its method, from the field lists' `method=` words
// (not from doc text): the paper RLS lists its own keys and no robust one; an
// SMC with reaching = "aware" lists reaching_time_s.
TEST(Provenance, EstimatorKeysFollowTheMethod) {
  const Scenario sc = load_scenario_string(
      "[[controller]]\ntype = \"smc-adaptive\"\nreaching = \"aware\"\n[controller.estimator]\n"
      "forgetting = [0.99, 0.99]\n[[controller]]\ntype = \"smc-fixed\"\n",
      "method.toml");
  const auto j = resolved_scenario_json(sc);
  const auto& aware = j["controller"][0];
  EXPECT_TRUE(aware.contains("reaching_time_s"));
  const auto& est = aware["estimator"];
  EXPECT_EQ(est["method"], "paper");
  EXPECT_EQ(est["forgetting"], nlohmann::json::array({0.99, 0.99}));
  EXPECT_TRUE(est.contains("covariance_max"));
  EXPECT_TRUE(est.contains("b_min"));
  for (const char* robust_key : {"directional_forgetting", "filter_bandwidth_rad_per_s", "load_in_self_tuning",
                                 "load_feedforward", "prior_covariance"})
    EXPECT_FALSE(est.contains(robust_key)) << robust_key;
  EXPECT_FALSE(j["controller"][1].contains("reaching_time_s"));
  EXPECT_FALSE(j["controller"][1]["estimator"].contains("load_in_self_tuning"));
}

TEST(Provenance, IntegratorThatRan) {
  Scenario sc = load_scenario_string(kScenario, "test.toml");
  EXPECT_EQ(integrator_run(sc), "rk4");
  sc.integrator = dcservo::Integrator::exact_zoh;
  EXPECT_NE(integrator_run(sc).find("RK4 while smooth coulomb_friction_nm > 0"), std::string::npos);
  sc.motor.coulomb_friction_nm = 0;
  for (auto& c : sc.schedule) c.parameters.coulomb_friction_nm = 0;
  EXPECT_EQ(integrator_run(sc), "exact-zoh");
  // Stick-slip friction (the default model) is piecewise linear: exact too.
  sc.motor.coulomb_friction_nm = 0.001;
  sc.motor.friction_model = dcservo::FrictionModel::stick_slip;
  for (auto& c : sc.schedule) c.parameters = sc.motor;
  EXPECT_EQ(integrator_run(sc), "exact-zoh");
}

TEST(Provenance, SummaryJsonCarriesIt) {
  set_command_line(3, std::array<const char*, 3>{"dcservo", "run", "my file.toml"}.data());
  const Scenario sc = load_scenario_string(kScenario, "test.toml");
  const auto j = summary_json(run_scenario(sc, false));
  const auto& p = j.at("provenance");
  std::ifstream in(std::string(DCSERVO_SOURCE_DIR) + "/VERSION");
  std::string version;
  in >> version;
  EXPECT_EQ(p["dcservo_version"], version);
  EXPECT_FALSE(p["git_revision"].get<std::string>().empty());
  EXPECT_EQ(p["command_line"], "dcservo run 'my file.toml'");
  EXPECT_NEAR(p["duration_run_s"].get<double>(), 0.05, 1e-12);
  EXPECT_EQ(p["duration_requested_s"], 0.05);
  EXPECT_EQ(p["integrator"], "rk4");
  EXPECT_EQ(p["resolved_scenario"]["name"], "provenance test");
  set_command_line("");
  EXPECT_TRUE(summary_json(run_scenario(sc, false))["provenance"]["command_line"].is_null());
}


TEST(Provenance, UndecodableArgvBytesAndFileNamesAreStoredEscaped) {
  // A Latin-1 file name and --out: bytes that are not UTF-8, which JSON cannot hold as they are.
  set_command_line(5, std::array<const char*, 5>{"dcservo", "run", "caf\xe9.toml", "--out", "r\xffs"}.data());
  const Scenario sc = load_scenario_string(kScenario, "caf\xe9.toml");
  std::string text;
  ASSERT_NO_THROW(text = summary_json(run_scenario(sc, false)).dump(2));
  const auto j = nlohmann::json::parse(text);
  // Bash's $'…' quoting gives back the very bytes.
  EXPECT_EQ(j["provenance"]["command_line"], "dcservo run $'caf\\xE9.toml' --out $'r\\xFFs'");
  EXPECT_EQ(j["scenario"]["source"], "caf\\xE9.toml");
  set_command_line("");
}
}  // namespace
