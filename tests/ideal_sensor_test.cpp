// Tests of dcservo/ideal_sensor.hpp: the controller sees the truth exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dcservo/ideal_sensor.hpp"

namespace dcservo {
namespace {

template <typename Scalar>
class IdealSensorTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(IdealSensorTest, Scalars);

TYPED_TEST(IdealSensorTest, ReturnsTheTrueStateExactly) {
  using S = TypeParam;
  IdealSensor<S> sensor;
  for (int k = 0; k < 100; ++k) {
    const MotorState<S> truth{S(0.013) * S(k * k) - S(3), S(-7.5) + S(k), S(0.1)};
    const Measurement<S> m = sensor.sample(truth, S(1e-3));
    EXPECT_EQ(m.angle_rad, truth.angle_rad);
    EXPECT_EQ(m.velocity_rad_per_s, truth.velocity_rad_per_s);
  }
  sensor.reset();
  const Measurement<S> m = sensor.sample({S(1), S(2), S(3)}, S(1e-3));
  EXPECT_EQ(m.angle_rad, S(1));
  EXPECT_EQ(m.velocity_rad_per_s, S(2));
}

TYPED_TEST(IdealSensorTest, PassesNonFiniteValuesThrough) {
  using S = TypeParam;
  IdealSensor<S> sensor;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const Measurement<S> m = sensor.sample({nan, std::numeric_limits<S>::infinity(), S(0)}, S(1e-3));
  EXPECT_TRUE(std::isnan(m.angle_rad));
  EXPECT_TRUE(std::isinf(m.velocity_rad_per_s));
}

}  // namespace
}  // namespace dcservo
