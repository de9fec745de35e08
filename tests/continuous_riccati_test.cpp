// Tests of dcservo/continuous_riccati.hpp: docs/model.md §8's gain, the Riccati
// residual and closed-loop stability on seeded random problems, failure on
// problems without a stabilising solution, and agreement with GNU Octave's
// `lqr` (control package) when octave-cli is installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "dcservo/continuous_riccati.hpp"
#include "dcservo/motor_parameters.hpp"

namespace dcservo {
namespace {

double paper_a() { return qube_servo_2<double>(Attachment::none).first_order_a_per_s(); }
double paper_b() { return qube_servo_2<double>(Attachment::none).first_order_b_rad_per_s2_per_v(); }

TEST(ContinuousRiccati, PaperGainOfSpecSection8) {
  const auto sol = paper_error_model_lqr(paper_a(), paper_b(), 1000.0, 1.0, 1.0);
  ASSERT_TRUE(sol.ok);
  EXPECT_NEAR(sol.k(0, 0), -31.62, 0.005);
  EXPECT_NEAR(sol.k(0, 1), -0.988, 0.0005);
  // For this structure K₁ = −√(q₁/R) exactly.
  EXPECT_NEAR(sol.k(0, 0), -std::sqrt(1000.0), 1e-9);
  EXPECT_LT(sol.relative_residual, 1e-12);
  EXPECT_LT(sol.closed_loop_max_real, 0.0);
}

// Independent check of a solution: residual recomputed here, X symmetric positive
// semi-definite, K = R⁻¹BᵀX, A − BK Hurwitz.
template <int N, int M>
void expect_valid_solution(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b,
                           const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, M, M>& r,
                           const CareSolution<N, M>& sol) {
  ASSERT_TRUE(sol.ok);
  const Eigen::Matrix<double, N, N>& x = sol.x;
  const Eigen::Matrix<double, N, N> residual =
      a.transpose() * x + x * a - x * b * r.inverse() * b.transpose() * x + q;
  const double scale = std::max({1.0, q.norm(), (a.transpose() * x).norm()});
  EXPECT_LT(residual.norm() / scale, 1e-10) << "X =\n" << x;
  EXPECT_LT((x - x.transpose()).norm(), 1e-10 * std::max(1.0, x.norm()));
  const auto x_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(x).eigenvalues();
  EXPECT_GT(x_eig.minCoeff(), -1e-9 * std::max(1.0, x.norm()));
  const Eigen::Matrix<double, M, N> k = r.ldlt().solve(b.transpose() * x);
  EXPECT_LT((k - sol.k).norm(), 1e-9 * std::max(1.0, k.norm()));
  const auto eig = Eigen::EigenSolver<Eigen::Matrix<double, N, N>>(a - b * sol.k).eigenvalues();
  for (int n = 0; n < N; ++n) EXPECT_LT(eig(n).real(), 0.0) << "closed-loop eigenvalue " << eig(n);
}

template <int N, int M>
struct Problem {
  Eigen::Matrix<double, N, N> a, q;
  Eigen::Matrix<double, N, M> b;
  Eigen::Matrix<double, M, M> r;
};

// A random (A, B) is controllable with probability one; Q = CᵀC + εI > 0, R = DᵀD + εI > 0.
template <int N, int M>
Problem<N, M> random_problem(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto fill = [&](auto& m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) m(i, j) = g(rng);
  };
  Problem<N, M> p;
  fill(p.a);
  p.a *= 2.0;  // typically some unstable eigenvalues
  fill(p.b);
  Eigen::Matrix<double, N, N> c;
  fill(c);
  p.q = c.transpose() * c + 0.1 * Eigen::Matrix<double, N, N>::Identity();
  Eigen::Matrix<double, M, M> d;
  fill(d);
  p.r = d.transpose() * d + 0.5 * Eigen::Matrix<double, M, M>::Identity();
  return p;
}

template <int N, int M>
void check_random_problems(unsigned seed) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 10; ++trial) {
    const Problem<N, M> p = random_problem<N, M>(rng);
    SCOPED_TRACE("N = " + std::to_string(N) + ", M = " + std::to_string(M) + ", trial " + std::to_string(trial));
    expect_valid_solution<N, M>(p.a, p.b, p.q, p.r, solve_care<N, M>(p.a, p.b, p.q, p.r));
  }
}

TEST(ContinuousRiccati, RandomProblemsSize2) {
  check_random_problems<2, 1>(1);
  check_random_problems<2, 2>(2);
}
TEST(ContinuousRiccati, RandomProblemsSize3) {
  check_random_problems<3, 1>(3);
  check_random_problems<3, 2>(4);
}

// An unstable mode that B cannot reach: no stabilising solution, reported as ok = false.
TEST(ContinuousRiccati, UnstabilisablePairIsRefused) {
  Eigen::Matrix2d a;
  a << 1.0, 0.0, 0.0, 2.0;
  const Eigen::Vector2d b(1.0, 0.0);
  const Eigen::Matrix2d q = Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 1, 1> r;
  r << 1.0;
  const auto sol = solve_care<2, 1>(a, b, q, r);
  EXPECT_FALSE(sol.ok);
}

// An uncontrollable but stable mode is stabilisable: a solution exists.
TEST(ContinuousRiccati, UncontrollableStableModeIsAccepted) {
  Eigen::Matrix2d a;
  a << -1.0, 0.0, 0.0, 2.0;
  const Eigen::Vector2d b(0.0, 1.0);
  const Eigen::Matrix2d q = Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 1, 1> r;
  r << 1.0;
  const auto sol = solve_care<2, 1>(a, b, q, r);
  expect_valid_solution<2, 1>(a, b, q, r, sol);
  // Scalar CARE on the controllable mode: 4x − x² + 1 = 0 → x = 2 + √5, k = x.
  EXPECT_NEAR(sol.k(0, 1), 2.0 + std::sqrt(5.0), 1e-9);
}

TEST(ContinuousRiccati, NonPositiveInputWeightIsRefused) {
  Eigen::Matrix2d a;
  a << 0, 1, 0, -1;
  const Eigen::Vector2d b(0, 1);
  Eigen::Matrix<double, 1, 1> r;
  r << 0.0;
  EXPECT_FALSE((solve_care<2, 1>(a, b, Eigen::Matrix2d::Identity(), r).ok));
  r << -1.0;
  EXPECT_FALSE((solve_care<2, 1>(a, b, Eigen::Matrix2d::Identity(), r).ok));
}

// ---- GNU Octave comparison ------------------------------------------------

std::string run_command(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *status = -1;
    return out;
  }
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  *status = ::pclose(pipe);
  return out;
}

bool octave_control_available() {
  int status = 0;
  const std::string out = run_command(
      "octave-cli --no-gui -q --eval \"pkg load control; printf('dcservo-ok\\n')\" 2>/dev/null", &status);
  return out.find("dcservo-ok") != std::string::npos;
}

template <typename Matrix>
std::string octave_matrix(const Matrix& m) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) os << m(i, j) << (j + 1 < m.cols() ? " " : "");
    os << (i + 1 < m.rows() ? "; " : "");
  }
  return os.str() + "]";
}

// K from Octave's lqr(A, B, Q, R), row-major.
template <int N, int M>
std::vector<double> octave_lqr(const Problem<N, M>& p) {
  const std::string script = "pkg load control; K = lqr(" + octave_matrix(p.a) + ", " + octave_matrix(p.b) + ", " +
                             octave_matrix(p.q) + ", " + octave_matrix(p.r) + "); printf('%.17g ', K.'); printf('\\n');";
  int status = 0;
  const std::string out = run_command("octave-cli --no-gui -q --eval \"" + script + "\" 2>/dev/null", &status);
  std::istringstream is(out);
  std::vector<double> k;
  for (double x; is >> x;) k.push_back(x);
  EXPECT_EQ(k.size(), std::size_t(N * M)) << "octave said: " << out << "\nscript: " << script;
  return k;
}

template <int N, int M>
void compare_with_octave(const Problem<N, M>& p, const std::string& label) {
  SCOPED_TRACE(label);
  const auto sol = solve_care<N, M>(p.a, p.b, p.q, p.r);
  ASSERT_TRUE(sol.ok);
  const std::vector<double> k = octave_lqr<N, M>(p);
  if (k.size() != std::size_t(N * M)) return;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j)
      EXPECT_NEAR(sol.k(i, j), k[i * N + j], 1e-7 * std::max(1.0, std::abs(k[i * N + j])))
          << "K(" << i << "," << j << ")";
}

TEST(ContinuousRiccatiOctave, AgreesWithOctaveLqr) {
  if (!octave_control_available())
    GTEST_SKIP() << "SKIPPED: octave-cli with the control package is not installed "
                    "(apt-get install octave octave-control); the comparison with Octave's lqr did not run";
  // The paper's error model with the default and two other weightings.
  for (const auto& [q1, q2, rw] : {std::tuple{1000.0, 1.0, 1.0}, std::tuple{50.0, 0.1, 0.2}, std::tuple{1e4, 10.0, 3.0}}) {
    Problem<2, 1> p;
    p.a << 0.0, 1.0, 0.0, -paper_a();
    p.b << 0.0, -paper_b();
    p.q = Eigen::Vector2d(q1, q2).asDiagonal();
    p.r << rw;
    compare_with_octave<2, 1>(p, "paper error model, q = [" + std::to_string(q1) + ", " + std::to_string(q2) +
                                     "], r = " + std::to_string(rw));
  }
  std::mt19937 rng(77);
  for (int trial = 0; trial < 3; ++trial) {
    compare_with_octave<2, 1>(random_problem<2, 1>(rng), "random 2x1 #" + std::to_string(trial));
    compare_with_octave<3, 1>(random_problem<3, 1>(rng), "random 3x1 #" + std::to_string(trial));
    compare_with_octave<3, 2>(random_problem<3, 2>(rng), "random 3x2 #" + std::to_string(trial));
  }
}

}  // namespace
}  // namespace dcservo
