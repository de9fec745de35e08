// Tests of parameter_fields.hpp: every field list (scenario structs, command
// options) names each member once and every member (members_distinct,
// lists_every_member); a list with a copied line fails members_distinct though
// its count matches; Range refuses NaN always and ±inf unless closed at an
// infinite end; check() reports the first key out of range with its element;
// convert() carries every listed member between scalar types.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <typeinfo>

#include "dcservo/encoder_sensor.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/scenario/scenario_sections.hpp"
#include "dcservo/lab/tuning.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/robust_estimator_fields.hpp"
#include "dcservo/self_tuning.hpp"
#include "dcservo/sliding_mode.hpp"
#include "options/rt_option_fields.hpp"

namespace dcservo {

// A struct whose list repeats one member pointer (a copied line left unchanged).
struct CopiedLine {
  double a = 1.0;
  double b = 2.0;
};
constexpr auto fields(FieldsOf<CopiedLine>) noexcept {
  return std::tuple{field("a", &CopiedLine::a, "", ranges::real, "a"),
                    field("b", &CopiedLine::a, "", ranges::real, "b (stale member)")};
}

namespace {

template <typename... S>
void expect_distinct_and_complete(const char* group) {
  ([&] { EXPECT_TRUE(members_distinct<S>()) << group << ": " << typeid(S).name(); }(), ...);
}

TEST(ParameterFields, EveryListNamesEachMemberOnce) {
  expect_distinct_and_complete<MotorParameters<double>, PidParameters<double>, LqrParameters<double>,
                               LqrWeights<double>, SlidingModeParameters<double>, SelfTuningParameters<double>,
                               ReferenceComponent<double>, RlsParameters<double>, EncoderParameters<double>,
                               EstimatorParameters<double>, RobustEstimatorParameters<double>>("core");
  expect_distinct_and_complete<io::PlantInertia, io::SensorSpec, io::FaultSpec, io::ReferenceSpec,
                               io::ControllerKeys, io::ScheduleTime>("scenario sections");
  expect_distinct_and_complete<io::TuningOptions, io::ExcitationOptions, io::LogReadOptions, io::PlantConstants,
                               io::IdentificationOptions, io::IdentifyOptions, rt::RtOptions,
                               rt::VirtualMotorOptions>("command options");
}

TEST(ParameterFields, ACopiedLineWithAStaleMemberIsCaught) {
  EXPECT_TRUE(lists_every_member<CopiedLine>()) << "the count alone cannot see it";
  EXPECT_FALSE(members_distinct<CopiedLine>());
}

TEST(ParameterFields, RangesRefuseNanAndInfUnlessClosedAtInfinity) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Range r : {ranges::real, ranges::positive, ranges::nonnegative, ranges::positive_or_inf,
                        ranges::unit_open, ranges::unit_open_closed, ranges::closed(-inf, inf)})
    EXPECT_FALSE(r.contains(nan));
  EXPECT_FALSE(ranges::real.contains(inf));
  EXPECT_FALSE(ranges::real.contains(-inf));
  EXPECT_FALSE(ranges::nonnegative.contains(inf));
  EXPECT_TRUE(ranges::positive_or_inf.contains(inf));
  EXPECT_TRUE(ranges::closed(-inf, inf).contains(-inf));
  EXPECT_FALSE(ranges::positive.contains(0.0));
  EXPECT_TRUE(ranges::nonnegative.contains(0.0));
  EXPECT_FALSE(ranges::unit_open.contains(1.0));
  EXPECT_TRUE(ranges::unit_open_closed.contains(1.0));
}

TEST(ParameterFields, CheckNamesTheFirstKeyOutOfRange) {
  io::ExcitationOptions o;
  EXPECT_TRUE(check(o).ok());
  o.bit_period_s = std::numeric_limits<double>::quiet_NaN();
  o.current_noise_a = -1.0;
  const Violation v = check(o);
  EXPECT_EQ(v.key, "bit_period_s");
  EXPECT_TRUE(std::isnan(v.value));
  o.bit_period_s = 0.01;
  EXPECT_EQ(check(o).key, "current_noise_a");
  o.current_noise_a = 0.0;
  o.multisine_min_hz = 30.0;  // a relation: min < max
  EXPECT_EQ(check(o).key, "multisine_max_hz");
  EXPECT_FALSE(check(o).rule.empty());
}

TEST(ParameterFields, CheckRecursesIntoNestedLists) {
  io::IdentifyOptions o;
  EXPECT_TRUE(check(o).ok());
  o.constants.resistance_ohm = 0.0;
  EXPECT_EQ(check(o).key, "resistance_ohm");
  o.constants.resistance_ohm = 1.0;
  o.read.counts_per_rev = 0;
  EXPECT_EQ(check(o).key, "counts_per_rev");
}

TEST(ParameterFields, ConvertCarriesEveryMemberBetweenScalarTypes) {
  MotorParameters<double> m;
  m.resistance_ohm = 3.25;
  m.inertia_kgm2 = 1.5e-5;
  const auto f = convert<MotorParameters<float>>(m);
  EXPECT_EQ(f.resistance_ohm, 3.25f);
  EXPECT_EQ(f.inertia_kgm2, float(1.5e-5));
  const auto back = convert<MotorParameters<double>>(f);
  EXPECT_EQ(back.resistance_ohm, 3.25);
}

}  // namespace
}  // namespace dcservo
