// Tests of the scenario key table (dcservo/scenario/scenario_schema.hpp), which is
// derived from the parameter structs' field lists: a file that sets nothing
// loads the structs' defaults, every key is well formed, and
// docs/scenario-keys.md is the table's current Markdown.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "dcservo/closed_loop.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/robust_estimator.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo::io {
namespace {

// The other direction: a file that sets nothing gives the core's defaults.
TEST(ScenarioSchema, EmptyFileLoadsTheCoreDefaults) {
  const Scenario sc = load_scenario_string(
      "[[controller]]\ntype = \"pid\"\n[[controller]]\ntype = \"smc-adaptive\"\n[[controller]]\ntype = \"lqr\"\n", "defaults.toml");
  const MotorParameters<double> m;
  EXPECT_EQ(sc.motor.resistance_ohm, m.resistance_ohm);
  EXPECT_EQ(sc.motor.inductance_h, m.inductance_h);
  EXPECT_DOUBLE_EQ(sc.motor.inertia_kgm2, m.inertia_kgm2);
  EXPECT_EQ(sc.motor.voltage_limit_v, m.voltage_limit_v);
  EXPECT_EQ(sc.duration_s, 10.0);
  EXPECT_EQ(sc.substeps, 10);
  EXPECT_EQ(sc.sensor.encoder.counts_per_rev, 2048);
  EXPECT_EQ(sc.controllers[0].pid()->kp, PidParameters<double>{}.kp);
  EXPECT_EQ(sc.controllers[0].pid()->ki, PidParameters<double>{}.ki);
  EXPECT_EQ(sc.controllers[0].pid()->kd, PidParameters<double>{}.kd);
  const auto& smc = *sc.controllers[1].smc();
  EXPECT_EQ(smc.c, SlidingModeParameters<double>{}.c);
  EXPECT_EQ(smc.estimator.rls.forgetting, RlsParameters<double>{}.forgetting);
  EXPECT_EQ(smc.estimator.rls.initial_covariance, RlsParameters<double>{}.initial_covariance);
  EXPECT_EQ(smc.estimator.rls.covariance_max, RlsParameters<double>{}.covariance_max);
  const auto r = sc.reference.evaluate(2.0);
  EXPECT_DOUBLE_EQ(r.angle_rad, paper_ramp<double>().evaluate(2.0).angle_rad);
}

// `applies` words are selector values, never doc text: every `key=word` names an
// enum key of its section or an enclosing one and one of that key's choices,
// every bare word is a choice of one of them; the estimator's method-specific
// keys name their method explicitly, and those words are exactly the methods.
TEST(ScenarioSchema, AppliesWordsAreTheSelectorsValues) {
  const auto selectors_over = [](std::string_view section) {
    std::vector<const KeySpec*> out;
    for (const KeySpec& k : scenario_schema())
      if (k.kind == ValueKind::string && !k.choices.empty() &&
          (k.section == section || (section.starts_with(k.section) && (k.section.empty() || section[k.section.size()] == '.'))))
        out.push_back(&k);
    return out;
  };
  std::set<std::string> method_words;
  for (const KeySpec& s : scenario_schema()) {
    const std::string id = std::string(s.section) + "." + std::string(s.key) + " (" + std::string(s.applies_to) + ")";
    if (s.applies_to.empty()) continue;
    const auto selectors = selectors_over(s.section);
    for_each_word(s.applies_to, [&](std::string_view w) {
      const auto eq = w.find('=');
      bool valid = false;
      for (const KeySpec* k : selectors)
        valid = valid || (eq == std::string_view::npos ? in_bar_list(k->choices, w)
                                                        : k->key == w.substr(0, eq) && in_bar_list(k->choices, w.substr(eq + 1)));
      EXPECT_TRUE(valid) << id << ": '" << w << "' is no value of a selector here";
      if (s.section == "controller.estimator" && eq != std::string_view::npos && w.substr(0, eq) == "method")
        method_words.insert(std::string(w.substr(eq + 1)));
      if (s.section == "controller.estimator")
        EXPECT_FALSE(w == "paper" || w == "robust") << id << ": a method word without its selector (method=" << w << ")";
    });
  }
  std::set<std::string> methods;
  for (const auto& e : enum_table(EnumTag<EstimatorMethod>{})) methods.insert(std::string(e.text));
  EXPECT_EQ(method_words, methods);
  // The selector decides, not the word alone: "paper" is also a reaching mode, so
  // the paper RLS's keys are read under reaching = "aware".
  EXPECT_NO_THROW((void)load_scenario_string("[[controller]]\ntype = \"smc-adaptive\"\nreaching = \"aware\"\n"
                                             "[controller.estimator]\nforgetting = [0.99, 0.99]\n",
                                             "aware.toml"));
}

// Invariants of the table itself.
TEST(ScenarioSchema, EveryKeyIsWellFormed) {
  std::set<std::string> seen;
  for (const KeySpec& s : scenario_schema()) {
    const std::string id = std::string(s.section) + "." + std::string(s.key) + " (" + std::string(s.applies_to) + ")";
    EXPECT_TRUE(seen.insert(id).second) << "duplicate key " << id;
    EXPECT_FALSE(s.doc.empty()) << id << " has no documentation";
    EXPECT_LE(s.min, s.max) << id;
    EXPECT_NE(find_key(s.section, s.key), nullptr);
    const bool numeric = s.kind == ValueKind::number || s.kind == ValueKind::integer || s.kind == ValueKind::number_pair;
    if (numeric && s.default_text.empty() && !s.required) {
      for (double d : {s.default_number, s.kind == ValueKind::number_pair ? s.default_second : s.default_number}) {
        const bool below = s.min_open ? !(d > s.min) : !(d >= s.min);
        const bool above = s.max_open ? !(d < s.max) : !(d <= s.max);
        EXPECT_FALSE(below || above) << id << ": default " << d << " outside " << allowed_text(s);
      }
    }
    if (s.kind == ValueKind::string && !s.required) {
      EXPECT_FALSE(s.choices.empty() && s.default_text != "(see meaning)") << id;
      if (!s.choices.empty() && s.default_text != "(unchanged)") {
        EXPECT_NE(("|" + std::string(s.choices) + "|").find("|" + std::string(s.default_text) + "|"),
                  std::string::npos)
            << id << ": default '" << s.default_text << "' not among " << s.choices;
      }
    }
  }
  // docs/model.md §10's keys exist under their exact names.
  for (const auto& [section, key] : std::initializer_list<std::pair<const char*, const char*>>{
           {"", "name"}, {"", "duration_s"}, {"", "sample_time_s"}, {"", "substeps"}, {"plant", "preset"},
           {"plant", "attachment"}, {"plant.schedule", "at_s"}, {"plant.schedule", "added_inertia_kgm2"},
           {"plant.schedule", "load_torque_nm"}, {"sensor", "model"}, {"sensor", "counts_per_rev"},
           {"reference", "type"}, {"reference", "amplitude_rad"}, {"reference", "frequency_hz"},
           {"reference", "slope_rad_per_s"}, {"controller", "type"}, {"controller", "c"}, {"controller", "r"},
           {"controller", "alpha"}, {"controller", "rho_min"}, {"controller", "rho"}, {"controller", "kp"},
           {"controller", "ki"}, {"controller", "kd"}, {"controller", "q"}, {"controller", "r_weight"},
           {"controller.estimator", "forgetting"}, {"controller.estimator", "initial_estimate"},
           {"controller.estimator", "initial_covariance"}, {"controller.estimator", "b_min"}})
    EXPECT_NE(find_key(section, key), nullptr) << section << "." << key;
}

TEST(ScenarioSchema, DocsAreUpToDate) {
  const std::string path = std::string(DCSERVO_SOURCE_DIR) + "/docs/scenario-keys.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path << " is missing; generate it with: build/dcservo keys > docs/scenario-keys.md";
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(text.str() == schema_markdown())
      << "docs/scenario-keys.md is out of date with the parameter structs' field lists; regenerate it with:\n"
         "  build/dcservo keys > docs/scenario-keys.md";
}

}  // namespace
}  // namespace dcservo::io
