// Tests of dcservo/lqr_controller.hpp: v = −K e + r_ff with the consistent
// feed-forward r_ff = (A_n ω_d + ω̇_d)/B_n (docs/model.md §8), on the nominal
// first-order plant ω̇ = −A_n ω + B_n v.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "dcservo/continuous_riccati.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/reference.hpp"

namespace dcservo {
namespace {

template <typename S>
LqrParameters<S> paper_lqr() {
  const auto plant = qube_servo_2<double>(Attachment::none);
  const double an = plant.first_order_a_per_s(), bn = plant.first_order_b_rad_per_s2_per_v();
  const auto sol = paper_error_model_lqr(an, bn, 1000.0, 1.0, 1.0);
  LqrParameters<S> p;
  p.gain = {S(sol.k(0, 0)), S(sol.k(0, 1))};
  p.nominal_a_per_s = S(an);
  p.nominal_b = S(bn);
  return p;
}

template <typename Scalar>
class LqrControllerTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LqrControllerTest, Scalars);

TYPED_TEST(LqrControllerTest, LawIsMinusKePlusFeedForward) {
  using S = TypeParam;
  const LqrParameters<S> p = paper_lqr<S>();
  LqrController<S> lqr(p);
  ControlInput<S> in;
  in.reference = {S(1.0), S(2.0), S(-3.0)};
  in.measurement = {S(0.9), S(2.5)};
  const double e1 = double(S(1.0)) - double(S(0.9)), e2 = 2.0 - 2.5;
  const double ff = (double(p.nominal_a_per_s) * 2.0 - 3.0) / double(p.nominal_b);
  const double expected = -(double(p.gain[0]) * e1 + double(p.gain[1]) * e2) + ff;
  EXPECT_NEAR(double(lqr.update(in)), expected, 1e-5);
  EXPECT_NEAR(double(lqr.signals().e1_rad), e1, 1e-6);
  EXPECT_NEAR(double(lqr.signals().e2_rad_per_s), e2, 1e-6);
}

// With zero error the command is exactly the feed-forward that makes the nominal
// model follow ω_d: ω̇_d = −A_n ω_d + B_n r_ff.
TYPED_TEST(LqrControllerTest, FeedForwardInvertsTheNominalModel) {
  using S = TypeParam;
  const LqrParameters<S> p = paper_lqr<S>();
  LqrController<S> lqr(p);
  const Reference<double> ref = paper_sine<double>();
  for (double t = 0.0; t < 2.0; t += 0.13) {
    const auto r = ref.evaluate(t);
    ControlInput<S> in;
    in.reference = {S(r.angle_rad), S(r.velocity_rad_per_s), S(r.acceleration_rad_per_s2)};
    in.measurement = {S(r.angle_rad), S(r.velocity_rad_per_s)};
    const double v = double(lqr.update(in));
    const double implied_accel = -double(p.nominal_a_per_s) * r.velocity_rad_per_s + double(p.nominal_b) * v;
    EXPECT_NEAR(implied_accel, r.acceleration_rad_per_s2, 1e-3 * (1.0 + std::abs(r.acceleration_rad_per_s2)));
  }
}

// Closed loop on the nominal first-order plant (exact ZOH discretisation of
// ω̇ = −A ω + B v): an initial error decays, tracking of the sine becomes exact.
TEST(LqrControllerLoop, TracksTheNominalPlant) {
  const LqrParameters<double> p = paper_lqr<double>();
  LqrController<double> lqr(p);
  const double a = p.nominal_a_per_s, b = p.nominal_b, ts = 1e-4;
  const Reference<double> ref = paper_sine<double>();
  double theta = 0.3, omega = 0.0;  // starts 0.3 rad off
  double late_max = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const double t = k * ts;
    ControlInput<double> in;
    in.reference = ref.evaluate(t);
    in.measurement = {theta, omega};
    in.sample_time_s = ts;
    const double v = lqr.update(in);
    // Exact solution of the first-order model over one hold.
    const double e = std::exp(-a * ts), w_inf = b / a * v;
    theta += w_inf * ts + (omega - w_inf) * (1.0 - e) / a;
    omega = w_inf + (omega - w_inf) * e;
    if (t > 2.0) late_max = std::max(late_max, std::abs(ref.evaluate(t + ts).angle_rad - theta));
  }
  // Sampling at 10 kHz leaves an error of the order of the hold (Ts·ω_d ≈ 5e-4 rad).
  EXPECT_LT(late_max, 2e-3);
}

TEST(LqrControllerLoop, ErrorDynamicsAreStable) {
  const LqrParameters<double> p = paper_lqr<double>();
  // ė = A_e e + B_e u, u = −K e: with the paper's A_e, B_e the closed loop is A_e − B_e K.
  Eigen::Matrix2d ae;
  ae << 0, 1, 0, -p.nominal_a_per_s;
  Eigen::Vector2d be(0, -p.nominal_b);
  Eigen::RowVector2d k(p.gain[0], p.gain[1]);
  const Eigen::Matrix2d acl = ae - be * k;
  const auto eig = Eigen::EigenSolver<Eigen::Matrix2d>(acl).eigenvalues();
  for (int n = 0; n < 2; ++n) EXPECT_LT(eig(n).real(), -1.0);
}

}  // namespace
}  // namespace dcservo
