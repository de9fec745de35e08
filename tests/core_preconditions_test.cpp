// The core constructors' preconditions (assert(check(p).ok()) in dc_motor,
// encoder_sensor, estimator, lqr_controller, pid, reference,
// rls_multi_forgetting, robust_estimator and sliding_mode .hpp): each aborts
// on a parameter set that check() refuses and accepts a valid one.
//
// Every build defines NDEBUG, so those asserts run only here: this source is
// compiled with -UNDEBUG (tests/CMakeLists.txt; the #error below keeps it so).
// One definition rule: the asserting constructors are inline members of class
// templates, and a program whose other translation units see them with NDEBUG
// would hold two definitions of the same specialisation (the linker keeps one,
// perhaps the one without the assert). So this test is a program of its own:
// it links the header-only dcservo::core and GoogleTest, not libdcservo, and
// no other translation unit of it includes a dcservo header. That also lets it
// test the scalar the library runs on (double), not a stand-in such as long
// double. None of these headers includes Eigen, whose eigen_assert also
// follows NDEBUG.
//
// Death tests fork ("fast" style): 15 of them, a few milliseconds each (the
// file runs in about 60 ms).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/robust_estimator.hpp"
#include "dcservo/sliding_mode.hpp"

#ifdef NDEBUG
#error "core_preconditions_test checks the asserts: compile it without NDEBUG"
#endif

namespace {

using namespace dcservo;
using S = double;
constexpr S kNan = std::numeric_limits<S>::quiet_NaN();

// The assertion of `header` (glibc prints "file:line: function: Assertion `expr' failed.").
std::string failed_in(const char* header) { return std::string(header) + ":[0-9]+: .*Assertion .*failed"; }

TEST(CorePreconditionsDeathTest, PidController) {
  PidParameters<S> bad;
  bad.kp = kNan;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)PidController<S>(bad), failed_in("pid\\.hpp"));
  ASSERT_TRUE(check(PidParameters<S>{}).ok());
  (void)PidController<S>(PidParameters<S>{});
}

TEST(CorePreconditionsDeathTest, LqrController) {
  LqrParameters<S> good;
  good.gain = {-31.6, -1.9};
  good.nominal_a_per_s = 40.0;
  good.nominal_b = 200.0;
  ASSERT_TRUE(check(good).ok());
  (void)LqrController<S>(good);
  for (int n = 0; n < 3; ++n) {
    LqrParameters<S> bad = good;
    if (n == 0) bad.gain[1] = kNan;
    if (n == 1) bad.nominal_a_per_s = std::numeric_limits<S>::infinity();
    if (n == 2) bad.nominal_b = 0.0;  // the feed-forward divides by B_n
    ASSERT_FALSE(check(bad).ok()) << n;
    EXPECT_DEATH((void)LqrController<S>(bad), failed_in("lqr_controller\\.hpp")) << n;
  }
}

TEST(CorePreconditionsDeathTest, RlsMultiForgetting) {
  RlsParameters<S> bad;
  bad.covariance_max[0] = bad.initial_covariance[0] / 2;  // a relation between members
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)RlsMultiForgetting<S>(bad), failed_in("rls_multi_forgetting\\.hpp"));
  (void)RlsMultiForgetting<S>(RlsParameters<S>{});
}

TEST(CorePreconditionsDeathTest, RobustEstimator) {
  RobustEstimatorParameters<S> bad;
  bad.change_memory_s = 0.0;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)RobustEstimator<S>(bad), failed_in("robust_estimator\\.hpp"));
  BBounds<S> crossed;
  crossed.b_min = 10.0;
  crossed.b_max = 1.0;
  ASSERT_FALSE(check(crossed).ok());
  EXPECT_DEATH((void)RobustEstimator<S>(RobustEstimatorParameters<S>{}, crossed), failed_in("robust_estimator\\.hpp"));
  (void)RobustEstimator<S>(RobustEstimatorParameters<S>{}, BBounds<S>{});
}

// Every key of EstimatorParameters lies in a part its members check as they are
// built (rls, robust with b_bounds), so a refused set aborts there, before
// Estimator's own assert, which sees the same set.
TEST(CorePreconditionsDeathTest, Estimator) {
  EstimatorParameters<S> bad_rls;
  bad_rls.rls.forgetting[1] = 0.0;
  ASSERT_FALSE(check(bad_rls).ok());
  EXPECT_DEATH((void)Estimator<S>(bad_rls), failed_in("rls_multi_forgetting\\.hpp"));
  EstimatorParameters<S> bad_bounds;
  bad_bounds.method = EstimatorMethod::robust;
  bad_bounds.b_bounds.b_max = bad_bounds.b_bounds.b_min / 2;
  ASSERT_FALSE(check(bad_bounds).ok());
  EXPECT_DEATH((void)Estimator<S>(bad_bounds), failed_in("robust_estimator\\.hpp"));
  EstimatorParameters<S> good;
  good.method = EstimatorMethod::robust;
  (void)Estimator<S>(good);
}

TEST(CorePreconditionsDeathTest, SlidingModeController) {
  SlidingModeParameters<S> bad;
  bad.c = 0.0;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)SlidingModeController<S>(bad), failed_in("sliding_mode\\.hpp"));
  SlidingModeParameters<S> fixed;
  fixed.mode = SwitchingGainMode::fixed;
  (void)SlidingModeController<S>(fixed);
}

TEST(CorePreconditionsDeathTest, EncoderSensor) {
  EncoderParameters<S> bad;
  bad.counts_per_rev = 0;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)EncoderSensor<S>(bad), failed_in("encoder_sensor\\.hpp"));
  (void)EncoderSensor<S>(EncoderParameters<S>{});
}

// Reference(c) asserts in add(c), which every component goes through.
TEST(CorePreconditionsDeathTest, Reference) {
  ReferenceComponent<S> bad;
  bad.frequency_hz = -1.0;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)Reference<S>(bad), failed_in("reference\\.hpp"));
  Reference<S> r{ReferenceComponent<S>{}};
  EXPECT_DEATH(r.add(bad), failed_in("reference\\.hpp"));
  EXPECT_TRUE(r.add(ReferenceComponent<S>{}));
}

// The constructor and set_parameters (a schedule's change) both check.
TEST(CorePreconditionsDeathTest, DcMotor) {
  MotorParameters<S> bad;
  bad.inertia_kgm2 = 0.0;
  ASSERT_FALSE(check(bad).ok());
  EXPECT_DEATH((void)DcMotor<S>(bad, 10), failed_in("dc_motor\\.hpp"));
  DcMotor<S> motor(MotorParameters<S>{}, 10);
  EXPECT_DEATH(motor.set_parameters(bad), failed_in("dc_motor\\.hpp"));
  MotorParameters<S> other;
  other.resistance_ohm *= 1.2;
  motor.set_parameters(other);
}

}  // namespace
