// Loader tests for the robust estimator's keys: estimator method "robust" and
// its tuning keys (each reaches the core RobustEstimatorParameters through
// make_controller), [[sensor.fault]], [sensor] jitter; errors name file, line and key.
#include <gtest/gtest.h>

#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

using namespace dcservo;
using dcservo::io::ConfigError;

namespace {
io::Scenario load(const std::string& text) { return io::load_scenario_string(text, "t.toml"); }
std::string smc(const std::string& est) {
  return "[[controller]]\ntype = \"smc-adaptive\"\n[controller.estimator]\n" + est;
}
std::string error_of(const std::string& text) {
  try {
    (void)load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RobustKeys, DefaultsAndValues) {
  const auto d = load(smc("method = \"robust\"\n"));
  const auto& e = d.controllers[0].smc()->estimator;
  EXPECT_EQ(e.method, EstimatorMethod::robust);
  const RobustEstimatorParameters<double> core;
  EXPECT_EQ(e.robust.filter_bandwidth_rad_per_s, core.filter_bandwidth_rad_per_s);
  EXPECT_EQ(e.robust.directional_forgetting, core.directional_forgetting);
  EXPECT_EQ(e.robust.prior_covariance, core.prior_covariance);
  EXPECT_EQ(e.robust.voltage_gate_v, core.voltage_gate_v);
  EXPECT_EQ(e.robust.velocity_gate_rad_per_s, core.velocity_gate_rad_per_s);
  EXPECT_EQ(e.robust.glitch_threshold_rad, core.glitch_threshold_rad);
  EXPECT_EQ(e.robust.outlier_threshold, core.outlier_threshold);
  EXPECT_EQ(e.robust.a_max, core.a_max);
  EXPECT_EQ(e.robust.load_max_rad_per_s2, core.load_max_rad_per_s2);
  EXPECT_TRUE(e.load_in_self_tuning);

  const auto s = load(smc("method = \"robust\"\nfilter_bandwidth_rad_per_s = 25.0\ndirectional_forgetting = 0.99\n"
                          "prior_covariance = [10.0, 1000.0]\nload_prior_covariance = 50.0\na_min = 1.0\na_max = 500.0\n"
                          "load_in_self_tuning = false\ninitial_load_estimate = 3.0\nb_min = 2.0\n"));
  const auto& r = s.controllers[0].smc()->estimator;
  EXPECT_EQ(r.robust.filter_bandwidth_rad_per_s, 25.0);
  EXPECT_EQ(r.robust.directional_forgetting, 0.99);
  EXPECT_EQ(r.robust.prior_covariance, (std::array<double, 3>{10.0, 1000.0, 50.0}));
  EXPECT_EQ(r.robust.a_min, 1.0);
  EXPECT_EQ(r.robust.a_max, 500.0);
  EXPECT_EQ(r.robust.initial_estimate[2], 3.0);
  EXPECT_EQ(r.b_bounds.b_min, 2.0);
  // the robust estimator projects to the same bounds (one pair, no copy)
  EXPECT_EQ(Estimator<double>(r).robust()->b_bounds().b_min, 2.0);
  EXPECT_FALSE(r.load_in_self_tuning);
  // the paper method keeps its defaults
  EXPECT_EQ(load(smc("")).controllers[0].smc()->estimator.method, EstimatorMethod::paper);
}

TEST(RobustKeys, MethodSpecificKeysAreRefused) {
  EXPECT_EQ(error_of(smc("filter_bandwidth_rad_per_s = 20.0\n")),
            "t.toml:4:1: key 'controller.estimator.filter_bandwidth_rad_per_s': does not apply to estimator method 'paper' (applies to: robust)");
  EXPECT_EQ(error_of(smc("method = \"robust\"\nforgetting = [0.99, 0.99]\n")),
            "t.toml:5:1: key 'controller.estimator.forgetting': does not apply to estimator method 'robust' (applies to: paper)");
  EXPECT_NE(error_of(smc("method = \"kalman\"\n")).find("one of: paper, robust"), std::string::npos);
  EXPECT_NE(error_of(smc("method = \"robust\"\ndirectional_forgetting = 1.5\n")).find("out of range"), std::string::npos);
  EXPECT_NE(error_of(smc("method = \"robust\"\na_min = 5.0\na_max = 1.0\n")).find("a_max must be"), std::string::npos);
  EXPECT_NE(error_of(smc("method = \"robust\"\nfilter_bandwidth_rad_per_s = 5000.0\n")).find("too large"), std::string::npos);
  EXPECT_NE(error_of("[[controller]]\ntype = \"smc-fixed\"\n[controller.estimator]\nmethod = \"robust\"\nload_in_self_tuning = true\n")
                .find("does not apply to controller type 'smc-fixed' (applies to: smc-adaptive)"), std::string::npos);
}

TEST(RobustKeys, SensorFaultsAndJitter) {
  const auto s = load("sample_time_s = 0.001\n[sensor]\nmodel = \"encoder\"\ncounts_per_rev = 1000\njitter_s = 0.0002\njitter_seed = 9\n"
                      "[[sensor.fault]]\nat_s = 2.0\nkind = \"glitch\"\nglitch_counts = 50\n"
                      "[[sensor.fault]]\nat_s = 1.0\nduration_s = 0.011\nkind = \"nan\"\nsignal = \"angle\"\n" + smc(""));
  ASSERT_EQ(s.sensor.faults.size(), 2u);
  EXPECT_EQ(s.sensor.faults[0].kind, SensorFaultKind::nan);  // sorted by time
  EXPECT_EQ(s.sensor.faults[0].first_sample, 1000u);
  EXPECT_EQ(s.sensor.faults[0].sample_count, 11u);
  EXPECT_EQ(s.sensor.faults[0].signal, FaultSignal::angle);
  EXPECT_EQ(s.sensor.faults[1].kind, SensorFaultKind::glitch);
  EXPECT_NEAR(s.sensor.faults[1].angle_offset_rad, 50 * 6.283185307179586 / 1000, 1e-12);
  EXPECT_EQ(s.sensor.faults[1].sample_count, 1u);
  EXPECT_EQ(s.sensor.jitter_s, 0.0002);
  EXPECT_EQ(s.loop_settings().jitter_seed, 9u);

  EXPECT_NE(error_of("[sensor]\njitter_s = 0.0006\n" + smc("")).find("key 'sensor.jitter_s'"), std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nkind = \"nan\"\n" + smc("")).find("key 'sensor.fault.at_s': missing"), std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 1.0\n" + smc("")).find("key 'sensor.fault.kind': missing"), std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 1.0\nkind = \"smoke\"\n" + smc("")).find("one of: nan, inf, -inf, stuck, glitch"), std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 11.0\nkind = \"nan\"\n" + smc("")).find("not before duration_s"), std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 1.0\nkind = \"nan\"\nglitch_counts = 3\n" + smc("")).find("does not apply to fault kind 'nan' (applies to: glitch)"), std::string::npos);
  // Keys that do not apply are refused, not ignored: `signal` on a stuck fault, encoder keys on an ideal sensor.
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 1.0\nkind = \"stuck\"\nsignal = \"angle\"\n" + smc(""))
                .find("t.toml:4:1: key 'sensor.fault.signal': does not apply to fault kind 'stuck' (applies to: nan, inf, -inf)"),
            std::string::npos);
  EXPECT_NE(error_of("[sensor]\nmodel = \"ideal\"\ncounts_per_rev = 1000\n" + smc(""))
                .find("t.toml:3:1: key 'sensor.counts_per_rev': does not apply to sensor model 'ideal' (applies to: encoder)"),
            std::string::npos);
  EXPECT_NE(error_of("[reference]\ntype = \"sine\"\nslope_rad_per_s = 1.0\n" + smc(""))
                .find("t.toml:3:1: key 'reference.slope_rad_per_s': does not apply to reference type 'sine' (applies to: ramp)"),
            std::string::npos);
  EXPECT_NE(error_of("[[sensor.fault]]\nat_s = 1.0\nkind = \"stuck\"\ncolour = 3\n" + smc("")).find("unknown key"), std::string::npos);
}

TEST(RobustKeys, RobustScenariosLoad) {
  for (const char* f : {"case-1-1-encoder", "case-2-2-encoder-removed", "load-step-encoder", "faults-encoder", "faults-jitter-encoder"})
    EXPECT_NO_THROW((void)io::load_scenario_file(std::string(DCSERVO_SOURCE_DIR) + "/scenarios/robust/" + f + ".toml")) << f;
}

// Every robust tunable set in the file reaches the core estimator, in both scalar types.
template <typename Scalar>
void keys_reach_the_core() {
  const auto sc = load(smc("method = \"robust\"\nchange_threshold = 7.5\nchange_memory_s = 0.08\n"
                           "change_holdoff_s = 0.45\nrestart_settle_level = 0.7\nsettle_time_constants = 4.0\n"
                           "max_glitch_run_s = 0.005\nrestart_filters_on_change = true\nload_step_ratio = 0.2\n"
                           "load_step_threshold = 3.0\nload_filter_bandwidth_rad_per_s = 40.0\n"
                           "load_highpass_rad_per_s = 3.0\nglitch_threshold_rad = 0.07\noutlier_threshold = 5.0\n"));
  const auto controller = io::make_controller<Scalar>(sc.controllers[0]);
  ASSERT_NE(controller.sliding_mode(), nullptr);
  const auto& q = controller.sliding_mode()->estimator().robust()->parameters();
  EXPECT_EQ(q.change_threshold, Scalar(7.5));
  EXPECT_EQ(q.change_memory_s, Scalar(0.08));
  EXPECT_EQ(q.change_holdoff_s, Scalar(0.45));
  EXPECT_EQ(q.restart_settle_level, Scalar(0.7));
  EXPECT_EQ(q.settle_time_constants, Scalar(4.0));
  EXPECT_EQ(q.max_glitch_run_s, Scalar(0.005));
  EXPECT_TRUE(q.restart_filters_on_change);
  EXPECT_EQ(q.load_step_ratio, Scalar(0.2));
  EXPECT_EQ(q.load_step_threshold, Scalar(3.0));
  EXPECT_EQ(q.load_filter_bandwidth_rad_per_s, Scalar(40.0));
  EXPECT_EQ(q.load_highpass_rad_per_s, Scalar(3.0));
  EXPECT_EQ(q.glitch_threshold_rad, Scalar(0.07));
  EXPECT_EQ(q.outlier_threshold, Scalar(5.0));
  // and a file that sets none of them gives the core's defaults
  const auto d = io::make_controller<Scalar>(load(smc("method = \"robust\"\n")).controllers[0]);
  const auto& r = d.sliding_mode()->estimator().robust()->parameters();
  const RobustEstimatorParameters<Scalar> core;
  EXPECT_EQ(r.change_threshold, core.change_threshold);
  EXPECT_EQ(r.change_memory_s, core.change_memory_s);
  EXPECT_EQ(r.change_holdoff_s, core.change_holdoff_s);
  EXPECT_EQ(r.restart_settle_level, core.restart_settle_level);
  EXPECT_EQ(r.settle_time_constants, core.settle_time_constants);
  EXPECT_EQ(r.max_glitch_run_s, core.max_glitch_run_s);
}
TEST(RobustKeys, EveryTunableReachesTheCoreDouble) { keys_reach_the_core<double>(); }
TEST(RobustKeys, EveryTunableReachesTheCoreFloat) { keys_reach_the_core<float>(); }

TEST(RobustKeys, TimesAreCheckedAgainstTheSampleTime) {
  EXPECT_NE(error_of("sample_time_s = 0.01\nsubsteps = 40\n" + smc("method = \"robust\"\nchange_memory_s = 0.005\n"))
                .find("key 'controller.estimator.change_memory_s': must be ≥ sample_time_s"), std::string::npos);
  EXPECT_NE(error_of(smc("method = \"robust\"\nrestart_settle_level = 1.0\n")).find("out of range"), std::string::npos);
  EXPECT_NE(error_of(smc("change_holdoff_s = 0.1\n")).find("does not apply to estimator method 'paper'"), std::string::npos);
}
