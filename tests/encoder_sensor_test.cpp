// Tests of dcservo/encoder_sensor.hpp: floor quantisation within one count,
// the Tustin velocity filter (unit DC gain on a ramp, −3 dB at the cut-off),
// and seeded, reproducible noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "dcservo/encoder_sensor.hpp"
#include "dcservo/gaussian_noise.hpp"

namespace dcservo {
namespace {

constexpr double kPi = 3.141592653589793;

template <typename Scalar>
class EncoderSensorTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(EncoderSensorTest, Scalars);

TYPED_TEST(EncoderSensorTest, QuantisationErrorWithinOneCount) {
  using S = TypeParam;
  EncoderSensor<S> sensor;  // 2048 counts/rev
  const double delta = 2 * kPi / 2048;
  EXPECT_NEAR(double(sensor.count_size_rad()), delta, 1e-7 * delta);
  const double slack = sizeof(S) == sizeof(double) ? 1e-12 : 2e-5;  // float rounding of θ itself
  for (int n = -2000; n <= 2000; ++n) {
    const double theta = 0.01237 * n + 1e-4;
    const double q = double(sensor.quantise(S(theta)));
    EXPECT_GE(theta - q, -slack) << theta;        // floor: never above the true angle
    EXPECT_LT(theta - q, delta + slack) << theta;  // less than one count below
    const double counts = q / double(sensor.count_size_rad());
    EXPECT_NEAR(counts, std::round(counts), 1e-3) << "not a whole count at " << theta;
  }
  // Exactly on a count edge stays on it; just below falls to the previous count.
  EXPECT_EQ(double(sensor.quantise(S(0))), 0.0);
  EXPECT_LT(double(sensor.quantise(S(-1e-6))), 0.0);
}

// quantise skips the division where θ·(1/Δ) is clearly between two integers; it must equal
// Δ·floor(θ/Δ) bit for bit everywhere: on count edges and the neighbouring floats, across
// magnitudes up to 10⁷ counts, for several resolutions, and at 0, ±inf and NaN.
TYPED_TEST(EncoderSensorTest, QuantiseIsTheDivisionsFloorBitForBit) {
  using S = TypeParam;
  std::uint64_t checked = 0, on_edge = 0;
  for (const int counts : {1, 3, 500, 1024, 2048, 4096, 100000}) {
    EncoderParameters<S> p;
    p.counts_per_rev = counts;
    const EncoderSensor<S> sensor(p);
    const S delta = sensor.count_size_rad();
    auto expect_same = [&](S theta) {
      const S want = delta * std::floor(theta / delta), got = sensor.quantise(theta);
      ++checked;
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << theta;
        return;
      }
      ASSERT_EQ(std::memcmp(&want, &got, sizeof(S)), 0) << "counts " << counts << " θ " << double(theta);
    };
    GaussianNoise g(7);
    for (int n = 0; n < 20000; ++n) {
      // an edge k·Δ at magnitudes from 1 to 10⁷ counts, then the floats around it
      const double k = std::round(std::exp(16.0 * g.uniform()) * (g.uniform() < 0.5 ? -1.0 : 1.0));
      S theta = S(k) * delta;
      for (int step = 0; step < 4; ++step) theta = std::nextafter(theta, -std::numeric_limits<S>::infinity());
      for (int step = 0; step < 9; ++step) {
        if (std::floor(theta / delta) * delta == theta) ++on_edge;
        expect_same(theta);
        theta = std::nextafter(theta, std::numeric_limits<S>::infinity());
      }
      expect_same(S(g.normal() * 1e3));
    }
    for (const S theta : {S(0), S(-0.0), std::numeric_limits<S>::infinity(), -std::numeric_limits<S>::infinity(),
                          std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::denorm_min(),
                          -std::numeric_limits<S>::denorm_min(), std::numeric_limits<S>::max()})
      expect_same(theta);
  }
  EXPECT_GT(on_edge, 1000u);  // the edges themselves were among the angles
  EXPECT_GT(checked, 1000000u);
}

TYPED_TEST(EncoderSensorTest, MeasuredAngleIsQuantisedTruth) {
  using S = TypeParam;
  EncoderSensor<S> sensor;
  for (int k = 0; k < 50; ++k) {
    const S theta = S(0.1 * k - 2.0);
    const auto m = sensor.sample({theta, S(0), S(0)}, S(1e-3));
    EXPECT_EQ(m.angle_rad, sensor.quantise(theta));
  }
}

// The first sample initialises the filter: ω_m(0) = 0 whatever the truth.
TYPED_TEST(EncoderSensorTest, FirstSampleHasZeroVelocity) {
  using S = TypeParam;
  EncoderSensor<S> sensor;
  EXPECT_EQ(sensor.sample({S(1), S(50), S(0)}, S(1e-3)).velocity_rad_per_s, S(0));
  sensor.reset();
  EXPECT_EQ(sensor.sample({S(2), S(50), S(0)}, S(1e-3)).velocity_rad_per_s, S(0));
}

// On a ramp θ = ω₀ t the filtered derivative converges to ω₀ (unit DC gain);
// with 2048 counts, the mean over the last second is within a count per second.
TYPED_TEST(EncoderSensorTest, VelocityConvergesToConstantSpeed) {
  using S = TypeParam;
  const double ts = 1e-3;
  for (int counts : {1 << 28, 2048}) {
    EncoderParameters<S> p;
    p.counts_per_rev = counts;
    EncoderSensor<S> sensor(p);
    const double omega = 3.0;
    double sum = 0.0, worst = 0.0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
      const auto m = sensor.sample({S(0.2 + omega * k * ts), S(omega), S(0)}, S(ts));
      if (k >= n / 2) {  // 1 s after start = 50 filter time constants
        sum += double(m.velocity_rad_per_s);
        worst = std::max(worst, std::abs(double(m.velocity_rad_per_s) - omega));
      }
    }
    const double mean = sum / (n / 2);
    const double delta = 2 * kPi / counts;
    if (counts > 1000000) {
      EXPECT_NEAR(mean, omega, sizeof(S) == sizeof(double) ? 1e-6 : 2e-2);
      EXPECT_LT(worst, sizeof(S) == sizeof(double) ? 1e-5 : 5e-2);
    } else {
      EXPECT_NEAR(mean, omega, 2.0 * delta / (n / 2 * ts) + 1e-4);
      EXPECT_LT(worst, 2.0 * 50.0 * delta);  // ripple of at most a count through the filter gain ≈ ω_c
    }
  }
}

// ω_c s/(s + ω_c) on θ = a sin(ω_c t): amplitude a ω_c/√2 and phase lead 45° vs θ̇... here
// checked as the amplitude (Tustin's warping at ω_c Ts = 0.05 is below 1e-3).
TEST(EncoderSensorFilter, MinusThreeDecibelsAtCutoff) {
  EncoderParameters<double> p;
  p.counts_per_rev = 1 << 30;
  EncoderSensor<double> sensor(p);
  const double wc = 50.0, ts = 1e-3, a = 0.5;
  double peak = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * ts;
    const auto m = sensor.sample({a * std::sin(wc * t), 0.0, 0.0}, ts);
    if (t > 1.0) peak = std::max(peak, std::abs(m.velocity_rad_per_s));
  }
  EXPECT_NEAR(peak, a * wc / std::sqrt(2.0), 2e-3 * a * wc);
}

// The cut-off is a parameter: a faster filter follows a speed step faster.
TEST(EncoderSensorFilter, CutoffSetsTheTimeConstant) {
  for (double wc : {20.0, 50.0, 200.0}) {
    EncoderParameters<double> p;
    p.counts_per_rev = 1 << 30;
    p.velocity_cutoff_rad_per_s = wc;
    EncoderSensor<double> sensor(p);
    const double ts = 1e-4, omega = 2.0;
    const int k_tau = int(std::round(1.0 / wc / ts));  // one time constant
    double v = 0.0;
    for (int k = 0; k <= k_tau; ++k) v = sensor.sample({omega * k * ts, omega, 0.0}, ts).velocity_rad_per_s;
    EXPECT_NEAR(v / omega, 1.0 - std::exp(-1.0), 0.01) << "ω_c = " << wc;
  }
}

TEST(EncoderSensorNoise, SeededReproducibleAndOfTheGivenSize) {
  EncoderParameters<double> p;
  p.counts_per_rev = 1 << 30;
  p.noise_std_rad = 0.01;
  p.noise_seed = 2024;
  EncoderSensor<double> a(p), b(p);
  EncoderParameters<double> q = p;
  q.noise_seed = 2025;
  EncoderSensor<double> c(q);
  std::vector<double> first;
  double sum2 = 0;
  bool differs = false;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const MotorState<double> truth{1.0, 0.0, 0.0};
    const double x = a.sample(truth, 1e-3).angle_rad;
    first.push_back(x);
    EXPECT_EQ(x, b.sample(truth, 1e-3).angle_rad);
    differs = differs || x != c.sample(truth, 1e-3).angle_rad;
    sum2 += (x - 1.0) * (x - 1.0);
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.01 * 5.0 / std::sqrt(2.0 * n));
  a.reset();  // replays the same noise
  for (int k = 0; k < 100; ++k) EXPECT_EQ(a.sample({1.0, 0.0, 0.0}, 1e-3).angle_rad, first[k]);
}

TEST(EncoderSensorNoise, NoNoiseByDefault) {
  EncoderSensor<double> sensor;
  const auto m1 = sensor.sample({0.5, 0.0, 0.0}, 1e-3);
  const auto m2 = sensor.sample({0.5, 0.0, 0.0}, 1e-3);
  EXPECT_EQ(m1.angle_rad, m2.angle_rad);
  EXPECT_EQ(m2.velocity_rad_per_s, 0.0);
}

}  // namespace
}  // namespace dcservo
