// divergence(): a non-finite plant state (any of θ, ω, i; NaN, +inf or −inf) is
// non_finite; a finite one is none or error_bound by |θ_d − θ| against
// kDivergedErrorRad, whatever the magnitudes.
#include "dcservo/divergence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dcservo {
namespace {

TEST(Divergence, AnyNonFiniteStateComponentIsNonFinite) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  SampleRecord<double> r{};
  for (double x : bad)
    for (int component = 0; component < 3; ++component) {
      MotorState<double> s{1.0, -2.0, 0.5};
      (component == 0 ? s.angle_rad : component == 1 ? s.velocity_rad_per_s : s.current_a) = x;
      EXPECT_EQ(divergence(r, s), Divergence::non_finite) << "component " << component << " = " << x;
    }
}

TEST(Divergence, AFiniteStateIsJudgedByTheTrackingError) {
  const double huge = std::numeric_limits<double>::max();
  SampleRecord<double> r{};
  const MotorState<double> extreme{huge, -huge, std::numeric_limits<double>::denorm_min()};
  EXPECT_EQ(divergence(r, extreme), Divergence::none);  // r's angles are 0: no error
  r.theta_ref_rad = kDivergedErrorRad;
  EXPECT_EQ(divergence(r, extreme), Divergence::none);  // the bound itself is still inside
  r.theta_ref_rad = std::nextafter(kDivergedErrorRad, 1e300);
  EXPECT_EQ(divergence(r, extreme), Divergence::error_bound);
  r.theta_rad = -huge;
  r.theta_ref_rad = huge;
  EXPECT_EQ(divergence(r, extreme), Divergence::error_bound);  // the error overflows to +inf
}

}  // namespace
}  // namespace dcservo
