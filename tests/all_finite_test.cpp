// all_finite() agrees with a std::isfinite per value for every combination of
// finite, extreme and non-finite values, in double, float and mixed.
#include "dcservo/all_finite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace dcservo {
namespace {

template <typename T>
std::vector<T> samples() {
  using L = std::numeric_limits<T>;
  return {T(0), -T(0), T(1.5), -T(2), L::max(), L::lowest(), L::min(), L::denorm_min(), -L::denorm_min(),
          L::infinity(), -L::infinity(), L::quiet_NaN(), -L::quiet_NaN()};
}

template <typename T>
void agrees_on_triples() {
  const auto v = samples<T>();
  for (T a : v)
    for (T b : v)
      for (T c : v) {
        const bool expected = std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
        EXPECT_EQ(all_finite(a, b, c), expected) << a << ", " << b << ", " << c;
        EXPECT_EQ(all_finite(a), bool(std::isfinite(a))) << a;
      }
}

TEST(AllFinite, AgreesWithIsfiniteInDouble) { agrees_on_triples<double>(); }
TEST(AllFinite, AgreesWithIsfiniteInFloat) { agrees_on_triples<float>(); }

TEST(AllFinite, MixedTypesKeepAFloatsInfinity) {
  EXPECT_FALSE(all_finite(1.0, std::numeric_limits<float>::infinity()));
  EXPECT_TRUE(all_finite(std::numeric_limits<double>::max(), std::numeric_limits<float>::max()));
}

}  // namespace
}  // namespace dcservo
