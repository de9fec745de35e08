// Estimator as one-of (estimator.hpp, issue #23): the run-time Estimator<Scalar>
// gives, bit for bit, what each method gives called directly (PaperEstimator,
// RobustMethodEstimator, and under them RlsMultiForgetting and RobustEstimator),
// alone and inside the sliding mode controller, on a closed loop with noise,
// held samples and a load torque; and the paper-only controller holds no robust
// estimator (checked at compile time).
#include "dcservo/estimator.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>
#include <utility>

#include "dcservo/dc_motor.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/sliding_mode.hpp"

namespace {

using namespace dcservo;

// --- compile time: the paper-only controller holds no robust estimator ---
template <typename Scalar>
constexpr bool paper_controller_holds_no_robust_estimator() {
  using Paper = PaperSlidingModeController<Scalar>;
  static_assert(std::is_same_v<typename Paper::EstimatorT, PaperEstimator<Scalar>>);
  static_assert(std::is_same_v<decltype(std::declval<const Paper&>().estimator()), const PaperEstimator<Scalar>&>);
  static_assert(!is_estimator_one_of_v<PaperEstimator<Scalar>> && is_estimator_one_of_v<Estimator<Scalar>>);
  // Too small to hold a RobustEstimator next to its parameters: no member of it, at any depth.
  static_assert(sizeof(Paper) < sizeof(SlidingModeParameters<Scalar>) + sizeof(RobustEstimator<Scalar>));
  static_assert(sizeof(PaperEstimator<Scalar>) < sizeof(RobustEstimator<Scalar>));
  // the one-of holds either (and so is at least the robust method's size)
  static_assert(sizeof(Estimator<Scalar>) >= sizeof(RobustMethodEstimator<Scalar>));
  // the per-sample path stays noexcept for every estimator type
  static_assert(noexcept(std::declval<Paper&>().update(std::declval<const ControlInput<Scalar>&>())));
  static_assert(noexcept(std::declval<SlidingModeController<Scalar>&>().update(std::declval<const ControlInput<Scalar>&>())));
  static_assert(noexcept(std::declval<SlidingModeController<Scalar, RobustMethodEstimator<Scalar>>&>().update(
      std::declval<const ControlInput<Scalar>&>())));
  static_assert(noexcept(std::declval<Estimator<Scalar>&>().update(
      std::declval<const Measurement<Scalar>&>(), Scalar(0), Scalar(0))));
  return true;
}
static_assert(paper_controller_holds_no_robust_estimator<float>());
static_assert(paper_controller_holds_no_robust_estimator<double>());

template <typename T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// The n-th configuration: method, ρ mode, reaching, load flags.
template <typename Scalar>
SlidingModeParameters<Scalar> configuration(int n) {
  SlidingModeParameters<Scalar> p;
  p.mode = n == 1 ? SwitchingGainMode::fixed : SwitchingGainMode::adaptive;
  if (n == 2) p.self_tuning.reaching = ReachingMode::aware;
  if (n >= 3) p.estimator.method = EstimatorMethod::robust;
  if (n == 4) p.estimator.load_feedforward = true;
  if (n == 5) p.estimator.load_in_self_tuning = false;
  if (n == 6) p.mode = SwitchingGainMode::fixed, p.estimator.method = EstimatorMethod::robust;
  return p;
}
constexpr int kConfigurations = 7;

/// Runs the loop with the one-of controller (which drives the plant) and the
/// concrete one fed the same inputs; every output compared bit for bit.
template <typename Scalar, typename Concrete>
void closed_loop_agrees(const SlidingModeParameters<Scalar>& p, int n) {
  SlidingModeController<Scalar> one_of(p);
  Concrete concrete(p);
  MotorParameters<Scalar> plant = qube_servo_2<Scalar>();
  plant.load_torque_nm = Scalar(0.004);  // a load, for d̂
  DcMotor<Scalar> motor(plant, 1, Integrator::exact_zoh);
  const Scalar ts = Scalar(1e-3);
  motor.prepare(double(ts));
  GaussianNoise rng(17 + std::uint64_t(n));
  ControlInput<Scalar> in;
  in.sample_time_s = ts;
  Scalar v = 0;
  for (int k = 0; k < 4000; ++k) {
    const Scalar t = Scalar(k) * ts;
    const Scalar w = Scalar(6);
    in.reference = {std::sin(w * t), w * std::cos(w * t), -w * w * std::sin(w * t), std::uint64_t(k / 1000)};
    if (k % 97 != 0 || k == 0)  // every 97th sample repeats the last: a held measurement
      in.measurement = {motor.state().angle_rad + Scalar(1e-4 * rng.normal()),
                        motor.state().velocity_rad_per_s + Scalar(1e-2 * rng.normal())};
    in.previous_voltage_v = v;
    const Scalar a = one_of.update(in), b = concrete.update(in);
    ASSERT_TRUE(same_bits(a, b)) << "configuration " << n << " k " << k << ": " << a << " vs " << b;
    ASSERT_TRUE(same_bits(one_of.signals(), concrete.signals())) << "configuration " << n << " k " << k;
    ASSERT_TRUE(same_bits(one_of.estimator().covariance(), concrete.estimator().covariance())) << k;
    ASSERT_TRUE(same_bits(one_of.estimator().b_for_control(), concrete.estimator().b_for_control())) << k;
    v = a > Scalar(5) ? Scalar(5) : (a < Scalar(-5) ? Scalar(-5) : a);
    motor.step(v, ts);
  }
  EXPECT_EQ(one_of.estimator().held_samples(), concrete.estimator().held_samples());
  EXPECT_GT(one_of.estimator().held_samples(), 0u);
  EXPECT_EQ(one_of.estimator().method(), p.estimator.method);
}

template <typename Scalar>
void controllers_agree() {
  for (int n = 0; n < kConfigurations; ++n) {
    const auto p = configuration<Scalar>(n);
    if (p.estimator.method == EstimatorMethod::paper)
      closed_loop_agrees<Scalar, PaperSlidingModeController<Scalar>>(p, n);
    else
      closed_loop_agrees<Scalar, SlidingModeController<Scalar, RobustMethodEstimator<Scalar>>>(p, n);
  }
}

TEST(EstimatorOneOf, ControllerBitIdenticalToEachMethodDouble) { controllers_agree<double>(); }
TEST(EstimatorOneOf, ControllerBitIdenticalToEachMethodFloat) { controllers_agree<float>(); }

/// The estimators alone: the one-of, the method type, and the method's own
/// estimator (RlsMultiForgetting on ω_m; RobustEstimator on the measurement).
template <typename Scalar>
void estimators_agree() {
  for (const EstimatorMethod method : {EstimatorMethod::paper, EstimatorMethod::robust}) {
    EstimatorParameters<Scalar> p;
    p.method = method;
    Estimator<Scalar> one_of(p);
    PaperEstimator<Scalar> paper = method == EstimatorMethod::paper ? PaperEstimator<Scalar>(p) : PaperEstimator<Scalar>();
    RobustMethodEstimator<Scalar> robust =
        method == EstimatorMethod::robust ? RobustMethodEstimator<Scalar>(p) : RobustMethodEstimator<Scalar>();
    RlsMultiForgetting<Scalar> rls(p.rls);
    RobustEstimator<Scalar> core(p.robust, p.b_bounds);
    ASSERT_EQ(one_of.rls() != nullptr, method == EstimatorMethod::paper);
    ASSERT_EQ(one_of.robust() != nullptr, method == EstimatorMethod::robust);
    GaussianNoise rng(5);
    Measurement<Scalar> m{};
    Scalar angle = 0;
    for (int k = 0; k < 5000; ++k) {
      const Scalar v = Scalar(2 * rng.normal());
      if (k % 89 != 0 || k == 0) {  // else held
        const Scalar w = Scalar(20 * std::sin(0.01 * k) + rng.normal());
        angle += w * Scalar(1e-3);
        m = {angle, w};
      }
      one_of.update(m, v, Scalar(1e-3));
      if (method == EstimatorMethod::paper) {
        paper.update(m, v, Scalar(1e-3));
        if (k % 89 != 0 || k == 0) (void)rls.update(m.velocity_rad_per_s, v, Scalar(1e-3));
        ASSERT_TRUE(same_bits(one_of.estimate(), paper.estimate())) << k;
        ASSERT_TRUE(same_bits(one_of.estimate(), rls.estimate())) << k;
        ASSERT_TRUE(same_bits(one_of.covariance(), rls.covariance())) << k;
        ASSERT_TRUE(same_bits(one_of.b_for_control(), project_b(rls.estimate().b_hat, p.b_bounds))) << k;
        ASSERT_EQ(one_of.load_estimate(), Scalar(0));
        ASSERT_EQ(one_of.self_tuning_load(), Scalar(0));
        ASSERT_EQ(one_of.load_feedforward(), Scalar(0));
      } else {
        robust.update(m, v, Scalar(1e-3));
        (void)core.update(m, v, Scalar(1e-3));
        ASSERT_TRUE(same_bits(one_of.estimate(), robust.estimate())) << k;
        ASSERT_TRUE(same_bits(one_of.estimate(), core.estimate())) << k;
        ASSERT_TRUE(same_bits(one_of.load_estimate(), core.load_estimate())) << k;
        ASSERT_TRUE(same_bits(one_of.self_tuning_load(), core.load_estimate())) << k;  // load_in_self_tuning
        ASSERT_TRUE(same_bits(one_of.covariance()[1], core.covariance_diagonal()[1])) << k;
        ASSERT_TRUE(same_bits(one_of.b_for_control(), robust.b_for_control())) << k;
      }
    }
    EXPECT_EQ(one_of.held_samples(), 5000u / 89u);
    if (method == EstimatorMethod::robust) {
      EXPECT_TRUE(same_bits(one_of.robust()->counters(), core.counters()));
    }
    one_of.reset();
    EXPECT_EQ(one_of.held_samples(), 0u);
    EXPECT_EQ(one_of.method(), method);
  }
}

TEST(EstimatorOneOf, EstimatorBitIdenticalToEachMethodDouble) { estimators_agree<double>(); }
TEST(EstimatorOneOf, EstimatorBitIdenticalToEachMethodFloat) { estimators_agree<float>(); }

}  // namespace
