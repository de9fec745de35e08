// DirectionalLeastSquares (robust/least_squares.hpp): exact data give the true
// θ; forgetting acts along the data only (wᵀRw unchanged for w ⊥ φ, P bounded
// over 10⁶ samples along one direction); tr R ≤ tr_max; Π keeps θ̂ in its box;
// a failed update changes nothing; forget_scale leaves the Schur complement.
#include <gtest/gtest.h>

#include <cmath>

#include "dcservo/gaussian_noise.hpp"
#include "dcservo/robust/least_squares.hpp"

using dcservo::GaussianNoise;
using dcservo::robust::DirectionalLeastSquares;
using dcservo::robust::LeastSquaresSettings;
using Vector = std::array<double, 3>;

namespace {
LeastSquaresSettings<double> settings(double directional_forgetting = 0.995) {
  const double inf = std::numeric_limits<double>::infinity();
  return {{1.0, 100.0, 0.0}, {100.0, 1e4, 1e4}, directional_forgetting, 1e9, {0.0, 1.0, -1e5}, {1e4, inf, 1e5}};
}
double quadratic(const DirectionalLeastSquares<double>::Matrix& r, const Vector& w) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += w[i] * r[i][j] * w[j];
  return s;
}
}  // namespace

TEST(LeastSquares, ExactDataGiveTheTrueParameters) {
  DirectionalLeastSquares<double> ls(settings());
  const Vector truth{45.0, 1074.0, 300.0};
  GaussianNoise rng(1);
  for (int k = 0; k < 5000; ++k) {
    const Vector phi{-20.0 * rng.normal(), rng.normal(), -1.0};
    const double y = phi[0] * truth[0] + phi[1] * truth[1] + phi[2] * truth[2];
    ASSERT_TRUE(ls.update(phi, y - ls.predict(phi)));
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ls.estimate()[i], truth[i], 1e-6 * truth[i]) << i;
}

TEST(LeastSquares, ForgettingActsAlongTheDataOnly) {
  for (double lambda : {0.995, 0.9}) {
    DirectionalLeastSquares<double> ls(settings(lambda));
    const Vector phi{-1.57, 0.066, -1.0};  // a ramp at constant speed: one direction only
    const Vector w{0.066, 1.57, 0.0};      // ⊥ φ
    const double before = quadratic(ls.information(), w);
    for (int k = 0; k < 1000000; ++k) {
      ASSERT_TRUE(ls.update(phi, 0.0));
      const auto& c = ls.covariance_diagonal();
      for (int n = 0; n < 3; ++n) {
        ASSERT_TRUE(std::isfinite(c[n])) << k;
        ASSERT_GT(c[n], 0.0) << k;
        ASSERT_LE(c[n], 10.0 * settings().prior_covariance[n]) << k;
      }
    }
    // unchanged up to the rounding of 10⁶ updates of the much larger information along φ
    const auto& r = ls.information();
    EXPECT_NEAR(quadratic(r, w), before, 1e-12 * (r[0][0] + r[1][1] + r[2][2])) << lambda;
    // along φ the information stays bounded (forgetting balances the data)
    EXPECT_LT(quadratic(ls.information(), phi), 1e3 * (phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]));
  }
}

TEST(LeastSquares, InformationTraceIsBounded) {
  auto s = settings(1.0);  // no forgetting: the trace grows with every sample until the bound
  s.information_trace_max = 1e4;
  DirectionalLeastSquares<double> ls(s);
  GaussianNoise rng(2);
  for (int k = 0; k < 20000; ++k) {
    const Vector phi{10.0 * rng.normal(), rng.normal(), -1.0};
    ASSERT_TRUE(ls.update(phi, rng.normal()));
    const auto& r = ls.information();
    ASSERT_LE(r[0][0] + r[1][1] + r[2][2], s.information_trace_max * (1.0 + 1e-12)) << k;
  }
}

TEST(LeastSquares, ProjectionKeepsEstimatesInBounds) {
  auto s = settings();
  s.lower = {0.0, 5.0, -50.0};
  s.upper = {100.0, 5000.0, 50.0};
  DirectionalLeastSquares<double> ls(s);
  GaussianNoise rng(5);
  for (int k = 0; k < 10000; ++k) {
    const Vector phi{rng.normal() * 10, rng.normal(), -1.0};
    ls.update(phi, rng.normal() * 1e5);
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(ls.estimate()[i], s.lower[i]);
      ASSERT_LE(ls.estimate()[i], s.upper[i]);
    }
  }
}

TEST(LeastSquares, AFailedUpdateChangesNothing) {
  DirectionalLeastSquares<double> ls(settings());
  ASSERT_TRUE(ls.update({-1.0, 0.5, -1.0}, 3.0));
  const auto theta = ls.estimate();
  const auto r = ls.information();
  EXPECT_FALSE(ls.update({-1.0, 0.5, -1.0}, NAN));  // θ̂ would not be finite
  EXPECT_FALSE(ls.update({1e200, 1e200, 0.0}, 1.0));  // R would not be finite
  EXPECT_EQ(ls.estimate(), theta);
  EXPECT_EQ(ls.information(), r);
}

TEST(LeastSquares, ResetInformationKeepsTheEstimate) {
  DirectionalLeastSquares<double> ls(settings());
  GaussianNoise rng(4);
  for (int k = 0; k < 100; ++k) ls.update({rng.normal(), rng.normal(), -1.0}, rng.normal());
  const auto theta = ls.estimate();
  ls.reset_information();
  EXPECT_EQ(ls.estimate(), theta);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(ls.covariance_diagonal()[i], settings().prior_covariance[i]);
}

// forget_scale: R − R₀ forgets what it knew along θ̂ and keeps the rest. So
// (R − R₀) θ̂ = 0, R − R₀ stays positive semidefinite, and along w ⊥ θ̂ the
// information is the Schur complement wᵀEw − (wᵀEθ̂)²/θ̂ᵀEθ̂, between 0 and what it was.
TEST(LeastSquares, ForgettingTheScaleKeepsWhatIsKnownOfTheRatio) {
  DirectionalLeastSquares<double> ls(settings());
  GaussianNoise rng(11);
  const Vector truth{45.0, 1074.0, 0.0};
  for (int k = 0; k < 2000; ++k) {  // the decoupled regression: φ₃ = 0
    const Vector phi{-20.0 * rng.normal() - 10.0, rng.normal() + 0.5, 0.0};
    ls.update(phi, phi[0] * truth[0] + phi[1] * truth[1] + 0.1 * rng.normal() - ls.predict(phi));
  }
  const auto theta = ls.estimate();
  const auto& prior = ls.prior_information();
  auto data_information = [&](int i, int j) { return ls.information()[i][j] - (i == j ? prior[i] : 0.0); };
  const double e00 = data_information(0, 0), e01 = data_information(0, 1), e11 = data_information(1, 1);
  const double w0 = theta[1], w1 = -theta[0];  // ⊥ θ̂ in the (A, B) plane
  const double wew = w0 * w0 * e00 + 2 * w0 * w1 * e01 + w1 * w1 * e11;
  const double weu = w0 * (e00 * theta[0] + e01 * theta[1]) + w1 * (e01 * theta[0] + e11 * theta[1]);
  const double ueu = theta[0] * (e00 * theta[0] + e01 * theta[1]) + theta[1] * (e01 * theta[0] + e11 * theta[1]);
  ASSERT_GT(ueu, 0.0);
  ls.forget_scale();
  const double f00 = data_information(0, 0), f01 = data_information(0, 1), f11 = data_information(1, 1);
  const double scale = e00 + e11;
  EXPECT_NEAR(f00 * theta[0] + f01 * theta[1], 0.0, 1e-9 * scale * std::abs(theta[1]));
  EXPECT_NEAR(f01 * theta[0] + f11 * theta[1], 0.0, 1e-9 * scale * std::abs(theta[1]));
  EXPECT_GE(f00, -1e-9 * scale);
  EXPECT_GE(f11, -1e-9 * scale);
  EXPECT_GE(f00 * f11 - f01 * f01, -1e-9 * scale * scale);
  const double kept = w0 * w0 * f00 + 2 * w0 * w1 * f01 + w1 * w1 * f11;
  EXPECT_NEAR(kept, wew - weu * weu / ueu, 1e-9 * wew);
  EXPECT_GT(kept, 0.0);
  EXPECT_LE(kept, wew * (1.0 + 1e-12));
  EXPECT_EQ(ls.estimate(), theta);  // θ̂ itself is kept
}

TEST(LeastSquares, SolveIsTheInverseOfAPositiveDefiniteMatrix) {
  const DirectionalLeastSquares<double>::Matrix r{{{4.0, 1.0, 0.5}, {1.0, 3.0, 0.2}, {0.5, 0.2, 2.0}}};
  const Vector b{1.0, -2.0, 0.5};
  Vector x{};
  ASSERT_TRUE(DirectionalLeastSquares<double>::solve(r, b, x));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2], b[i], 1e-12);
  const DirectionalLeastSquares<double>::Matrix indefinite{{{1.0, 2.0, 0.0}, {2.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
  EXPECT_FALSE(DirectionalLeastSquares<double>::solve(indefinite, b, x));
}
