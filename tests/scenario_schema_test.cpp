// Tests of the scenario key table (dcservo/io/scenario_schema.hpp): its
// defaults equal the numeric core's struct defaults, every key is well formed,
// and docs/scenario-keys.md is the table's current Markdown.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "dcservo/closed_loop.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/robust_estimator.hpp"
#include "dcservo/sample_record.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo::io {
namespace {

double def(std::string_view section, std::string_view key) {
  const KeySpec* s = find_key(section, key);
  if (s == nullptr) {
    ADD_FAILURE() << "schema has no key " << section << "." << key;
    return std::nan("");
  }
  return s->default_number;
}
double def2(std::string_view section, std::string_view key) {
  const KeySpec* s = find_key(section, key);
  return s ? s->default_second : std::nan("");
}

TEST(ScenarioSchema, TopLevelDefaultsEqualLoopSettings) {
  const LoopSettings<double> loop;
  EXPECT_EQ(def("", "duration_s"), loop.duration_s);
  EXPECT_EQ(def("", "sample_time_s"), loop.sample_time_s);
  EXPECT_EQ(def("", "substeps"), loop.substeps);
}

TEST(ScenarioSchema, PlantDefaultsEqualThePreset) {
  using Q = QubeServo2;
  const MotorParameters<double> m;
  EXPECT_EQ(def("plant", "resistance_ohm"), Q::resistance_ohm);
  EXPECT_EQ(def("plant", "inductance_h"), Q::inductance_h);
  EXPECT_EQ(def("plant", "torque_constant_nm_per_a"), Q::torque_constant_nm_per_a);
  EXPECT_EQ(def("plant", "backemf_constant_v_s_per_rad"), Q::backemf_constant_v_s_per_rad);
  EXPECT_EQ(def("plant", "rotor_inertia_kgm2"), Q::rotor_inertia_kgm2);
  EXPECT_EQ(def("plant", "hub_mass_kg"), Q::hub_mass_kg);
  EXPECT_EQ(def("plant", "hub_radius_m"), Q::hub_radius_m);
  EXPECT_EQ(def("plant", "disk_mass_kg"), Q::disk_mass_kg);
  EXPECT_EQ(def("plant", "disk_radius_m"), Q::disk_radius_m);
  EXPECT_EQ(def("plant", "voltage_limit_v"), Q::voltage_limit_v);
  EXPECT_EQ(def("plant", "viscous_friction_nm_s_per_rad"), m.viscous_friction_nm_s_per_rad);
  EXPECT_EQ(def("plant", "coulomb_friction_nm"), m.coulomb_friction_nm);
  EXPECT_EQ(def("plant", "coulomb_smoothing_rad_per_s"), m.coulomb_smoothing_rad_per_s);
  EXPECT_EQ(def("plant", "load_torque_nm"), m.load_torque_nm);
  EXPECT_EQ(def("plant", "added_inertia_kgm2"), 0.0);
  EXPECT_EQ(find_key("plant", "preset")->default_text, "qube-servo-2");
  EXPECT_EQ(find_key("plant", "attachment")->default_text, "none");
  // The struct's default inertia is the preset's without attachment.
  EXPECT_DOUBLE_EQ(m.inertia_kgm2, qube_servo_2_inertia_kgm2(Attachment::none));
}

TEST(ScenarioSchema, SensorDefaultsEqualEncoderParameters) {
  const EncoderParameters<double> e;
  EXPECT_EQ(def("sensor", "counts_per_rev"), e.counts_per_rev);
  EXPECT_EQ(def("sensor", "velocity_cutoff_rad_per_s"), e.cutoff_rad_per_s);
  EXPECT_EQ(def("sensor", "noise_std_rad"), e.noise_std_rad);
  EXPECT_EQ(def("sensor", "noise_seed"), double(e.noise_seed));
  EXPECT_EQ(find_key("sensor", "model")->default_text, "ideal");
}

TEST(ScenarioSchema, ReferenceDefaultsAreThePaperReferences) {
  const auto ramp = paper_ramp<double>().component(0);
  const auto sine = paper_sine<double>().component(0);
  EXPECT_EQ(def("reference", "slope_rad_per_s"), ramp.slope_rad_per_s);
  EXPECT_EQ(def("reference", "amplitude_rad"), sine.amplitude_rad);
  EXPECT_EQ(def("reference", "frequency_hz"), sine.frequency_hz);
  EXPECT_EQ(def("reference", "phase_rad"), sine.phase_rad);
  EXPECT_EQ(def("reference", "rise_time_s"), ReferenceComponent<double>{}.rise_time_s);
  EXPECT_EQ(find_key("reference", "type")->default_text, "ramp");
}

TEST(ScenarioSchema, ControllerDefaultsEqualTheCoreParameters) {
  const PidParameters<double> pid;
  EXPECT_EQ(def("controller", "kp"), pid.kp);
  EXPECT_EQ(def("controller", "ki"), pid.ki);
  EXPECT_EQ(def("controller", "kd"), pid.kd);
  EXPECT_EQ(def("controller", "anti_windup"), pid.anti_windup ? 1.0 : 0.0);
  const SlidingModeParameters<double> smc;
  EXPECT_EQ(def("controller", "c"), smc.c);
  EXPECT_EQ(def("controller", "rho"), smc.rho);
  EXPECT_EQ(def("controller", "r"), smc.self_tuning.increase_ratio);
  EXPECT_EQ(def("controller", "alpha"), smc.self_tuning.reduction);
  EXPECT_EQ(def("controller", "rho_min"), smc.self_tuning.rho_min);
  const ControllerSpec spec;
  EXPECT_EQ(def("controller", "q"), spec.lqr_q[0]);
  EXPECT_EQ(def2("controller", "q"), spec.lqr_q[1]);
  EXPECT_EQ(def("controller", "r_weight"), spec.lqr_r_weight);
}

TEST(ScenarioSchema, EstimatorDefaultsEqualRlsParameters) {
  const RlsParameters<double> rls;
  const EstimatorParameters<double> est;
  const std::string_view s = "controller.estimator";
  EXPECT_EQ(def(s, "forgetting"), rls.forgetting[0]);
  EXPECT_EQ(def2(s, "forgetting"), rls.forgetting[1]);
  EXPECT_EQ(def(s, "initial_estimate"), rls.initial_estimate[0]);
  EXPECT_EQ(def2(s, "initial_estimate"), rls.initial_estimate[1]);
  EXPECT_EQ(def(s, "initial_covariance"), rls.initial_covariance[0]);
  EXPECT_EQ(def2(s, "initial_covariance"), rls.initial_covariance[1]);
  EXPECT_EQ(def(s, "covariance_max"), rls.covariance_max[0]);
  EXPECT_EQ(def2(s, "covariance_max"), rls.covariance_max[1]);
  EXPECT_EQ(def(s, "b_min"), est.b_min);
  EXPECT_EQ(def(s, "b_max"), est.b_max);
}

TEST(ScenarioSchema, RobustEstimatorDefaultsEqualItsParameters) {
  const RobustEstimatorParameters<double> p;
  const std::string_view s = "controller.estimator";
  EXPECT_EQ(def(s, "filter_bandwidth_rad_per_s"), p.filter_bandwidth_rad_per_s);
  EXPECT_EQ(def(s, "directional_forgetting"), p.forgetting);
  EXPECT_EQ(def(s, "initial_load_estimate"), p.initial_estimate[2]);
  EXPECT_EQ(def(s, "prior_covariance"), p.initial_covariance[0]);
  EXPECT_EQ(def2(s, "prior_covariance"), p.initial_covariance[1]);
  EXPECT_EQ(def(s, "load_prior_covariance"), p.initial_covariance[2]);
  EXPECT_EQ(def(s, "information_trace_max"), p.information_trace_max);
  EXPECT_EQ(def(s, "a_bounds"), p.a_min);
  EXPECT_EQ(def2(s, "a_bounds"), p.a_max);
  EXPECT_EQ(def(s, "load_max_rad_per_s2"), p.d_max);
  EXPECT_EQ(def(s, "voltage_gate_v"), p.voltage_gate_v);
  EXPECT_EQ(def(s, "velocity_gate_rad_per_s"), p.velocity_gate_rad_per_s);
  EXPECT_EQ(def(s, "outlier_threshold"), p.outlier_threshold);
  EXPECT_EQ(def(s, "load_highpass_rad_per_s"), p.load_highpass_rad_per_s);
  EXPECT_EQ(def(s, "load_filter_bandwidth_rad_per_s"), p.load_filter_bandwidth_rad_per_s);
  EXPECT_EQ(def(s, "load_step_threshold"), p.load_step_threshold);
  EXPECT_EQ(def(s, "glitch_threshold_rad"), p.glitch_threshold_rad);
}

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
  EXPECT_EQ(sc.controllers[0].pid.kp, PidParameters<double>{}.kp);
  EXPECT_EQ(sc.controllers[0].pid.ki, PidParameters<double>{}.ki);
  EXPECT_EQ(sc.controllers[0].pid.kd, PidParameters<double>{}.kd);
  const auto& smc = sc.controllers[1].smc;
  EXPECT_EQ(smc.c, SlidingModeParameters<double>{}.c);
  EXPECT_EQ(smc.estimator.rls.forgetting, RlsParameters<double>{}.forgetting);
  EXPECT_EQ(smc.estimator.rls.initial_covariance, RlsParameters<double>{}.initial_covariance);
  EXPECT_EQ(smc.estimator.rls.covariance_max, RlsParameters<double>{}.covariance_max);
  const auto r = sc.reference.evaluate(2.0);
  EXPECT_DOUBLE_EQ(r.angle_rad, paper_ramp<double>().evaluate(2.0).angle_rad);
}

// Invariants of the table itself.
TEST(ScenarioSchema, EveryKeyIsWellFormed) {
  std::set<std::string> seen;
  for (const KeySpec& s : scenario_schema()) {
    const std::string id = std::string(s.section) + "." + std::string(s.key);
    EXPECT_TRUE(seen.insert(id).second) << "duplicate key " << id;
    EXPECT_FALSE(s.doc.empty()) << id << " has no documentation";
    EXPECT_LE(s.min, s.max) << id;
    EXPECT_EQ(find_key(s.section, s.key), &s);
    const bool numeric = s.kind == ValueKind::number || s.kind == ValueKind::integer || s.kind == ValueKind::number_pair;
    if (numeric && s.default_text.empty() && !s.required) {
      for (double d : {s.default_number, s.kind == ValueKind::number_pair ? s.default_second : s.default_number}) {
        const bool below = s.min_open ? !(d > s.min) : !(d >= s.min);
        const bool above = s.max_open ? !(d < s.max) : !(d <= s.max);
        EXPECT_FALSE(below || above) << id << ": default " << d << " outside " << allowed_text(s);
      }
    }
    if (s.kind == ValueKind::string && !s.choices.empty() && !s.required && s.default_text.find('(') != 0) {
      EXPECT_NE(("|" + std::string(s.choices) + "|").find("|" + std::string(s.default_text) + "|"), std::string::npos)
          << id << ": default '" << s.default_text << "' not among " << s.choices;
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
      << "docs/scenario-keys.md is out of date with src/scenario_schema.cpp; regenerate it with:\n"
         "  build/dcservo keys > docs/scenario-keys.md";
}

// docs/scenario.md documents every CSV column (kSignalNames) with its unit.
TEST(ScenarioSchema, ScenarioDocListsEveryCsvColumn) {
  const std::string path = std::string(DCSERVO_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::ostringstream text;
  text << in.rdbuf();
  for (std::string_view name : kSignalNames)
    EXPECT_NE(text.str().find("| `" + std::string(name) + "` |"), std::string::npos)
        << "docs/scenario.md has no row for the CSV column " << name;
  for (const char* key : {"rms_error_deg", "max_abs_error_deg", "energy_paper_j", "energy_electrical_j"})
    EXPECT_NE(text.str().find("| `" + std::string(key) + "` |"), std::string::npos) << key;
}

}  // namespace
}  // namespace dcservo::io
