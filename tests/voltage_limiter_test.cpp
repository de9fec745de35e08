// Tests of dcservo/voltage_limiter.hpp: v(k) = clamp(v_cmd, ±V_max); a
// non-finite command or limit applies 0 V with a fault flag (docs/model.md §4).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dcservo/voltage_limiter.hpp"

namespace dcservo {
namespace {

template <typename Scalar>
class VoltageLimiterTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(VoltageLimiterTest, Scalars);

TYPED_TEST(VoltageLimiterTest, ClampsAndFlagsSaturation) {
  using S = TypeParam;
  for (double cmd = -12.0; cmd <= 12.0; cmd += 0.25) {
    const auto out = limit_voltage(S(cmd), S(5));
    EXPECT_LE(std::abs(double(out.voltage_v)), 5.0);
    EXPECT_EQ(out.saturated, std::abs(cmd) > 5.0) << cmd;
    if (!out.saturated) {
      EXPECT_EQ(out.voltage_v, S(cmd));
    } else {
      EXPECT_EQ(out.voltage_v, S(cmd > 0 ? 5 : -5));
    }
    EXPECT_FALSE(out.non_finite_command);
    EXPECT_FALSE(out.bad_limit);
  }
  // Exactly at the limit is not saturation.
  EXPECT_FALSE(limit_voltage(S(5), S(5)).saturated);
  EXPECT_FALSE(limit_voltage(S(-5), S(5)).saturated);
}

TYPED_TEST(VoltageLimiterTest, NonFiniteCommandAppliesZero) {
  using S = TypeParam;
  for (S bad : {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                -std::numeric_limits<S>::infinity()}) {
    const auto out = limit_voltage(bad, S(5));
    EXPECT_EQ(out.voltage_v, S(0));
    EXPECT_TRUE(out.non_finite_command);
    EXPECT_FALSE(out.saturated);
  }
}

TYPED_TEST(VoltageLimiterTest, BadLimitAppliesZero) {
  using S = TypeParam;
  for (S limit : {S(0), S(-1), std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity()}) {
    const auto out = limit_voltage(S(1), limit);
    EXPECT_EQ(out.voltage_v, S(0));
    EXPECT_TRUE(out.bad_limit);
  }
}

static_assert(limit_voltage(7.0, 5.0).voltage_v == 5.0, "usable in constant expressions");

}  // namespace
}  // namespace dcservo
