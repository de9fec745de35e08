// Property: 10^5 random (state, reference, estimate, covariance) inputs to
// every controller's step give a finite voltage within ±V_max after
// limit_voltage; the sliding mode controllers (both estimators) themselves
// return finite commands. Seeded; double and float.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dcservo/controller.hpp"
#include "dcservo/voltage_limiter.hpp"

using namespace dcservo;

namespace {

template <typename Scalar>
void property(std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return Scalar(std::uniform_real_distribution<double>(lo, hi)(rng)); };
  auto lu = [&](double lo_exp, double hi_exp) { return Scalar(std::pow(10.0, std::uniform_real_distribution<double>(lo_exp, hi_exp)(rng))); };
  int smc_calls = 0;
  for (int n = 0; n < 100000; ++n) {
    const int kind = n % 6;
    AnyController<Scalar> c;
    bool smc = false;
    if (kind == 0) {
      PidParameters<Scalar> p;
      p.anti_windup = n % 12 == 0;
      c = PidController<Scalar>(p);
    } else if (kind == 1) {
      LqrParameters<Scalar> p;
      p.gain = {Scalar(-31.62), Scalar(-0.988)};
      p.nominal_a_per_s = Scalar(45.1);
      p.nominal_b = Scalar(1074.6);
      c = LqrController<Scalar>(p);
    } else {
      SlidingModeParameters<Scalar> p;
      p.mode = kind % 2 ? SwitchingGainMode::fixed : SwitchingGainMode::adaptive;
      p.c = lu(-1, 2.5);
      p.rho = u(0, 2000);
      p.estimator.method = kind >= 4 ? EstimatorMethod::robust : EstimatorMethod::paper;
      p.estimator.rls.initial_estimate = {u(-1e3, 1e3), u(-1e4, 1e4)};
      p.estimator.rls.initial_covariance = {lu(-6, 4), lu(-6, 8)};
      p.estimator.robust.initial_estimate = {u(0, 1e3), u(1, 1e4), u(-1e4, 1e4)};
      p.estimator.robust.prior_covariance = {lu(-3, 4), lu(-3, 6), lu(-3, 6)};
      if (n % 3 == 0) {  // the load-rejection configuration (docs/robust-estimation.md)
        p.estimator.load_feedforward = true;
        p.estimator.robust.load_filter_bandwidth_rad_per_s = u(0, 100);
        p.estimator.robust.load_step_threshold = u(0, 10);
      }
      c = SlidingModeController<Scalar>(p);
      smc = true;
    }
    const Scalar limit = u(0.5, 24);
    Scalar previous = u(-limit, limit);
    for (int k = 0; k < 3; ++k) {
      ControlInput<Scalar> in;
      in.measurement = {u(-1e3, 1e3), u(-500, 500)};
      in.reference = {u(-1e3, 1e3), u(-500, 500), u(-1e5, 1e5)};
      in.previous_voltage_v = previous;
      in.sample_time_s = lu(-5, -1);
      const Scalar command = c.update(in);
      if (smc) {
        ASSERT_TRUE(std::isfinite(command)) << "n " << n << " kind " << kind;
        ++smc_calls;
      }
      const auto v = limit_voltage(command, limit);
      ASSERT_TRUE(std::isfinite(v.voltage_v)) << "n " << n << " kind " << kind;
      ASSERT_LE(std::abs(v.voltage_v), limit) << "n " << n << " kind " << kind;
      previous = v.voltage_v;
    }
  }
  EXPECT_GT(smc_calls, 100000);
}

}  // namespace

TEST(ControllerProperty, RandomInputsGiveBoundedVoltageDouble) { property<double>(20240601u); }
TEST(ControllerProperty, RandomInputsGiveBoundedVoltageFloat) { property<float>(20240602u); }

TEST(ControllerProperty, NonFiniteMeasurementNeverLeavesTheLimiter) {
  // The loop's guard makes measurements finite; even unguarded, the limiter gives 0 V.
  SlidingModeParameters<double> p;
  p.estimator.method = EstimatorMethod::robust;
  SlidingModeController<double> smc(p);
  ControlInput<double> in;
  in.measurement = {std::nan(""), INFINITY};
  const auto v = limit_voltage(smc.update(in), 5.0);
  EXPECT_TRUE(std::isfinite(v.voltage_v));
  EXPECT_LE(std::abs(v.voltage_v), 5.0);
}
