// dcservo/continuous_riccati.hpp — continuous algebraic Riccati equation and
// LQR gain (paper Eq. 38; docs/model.md §8).
//
//   Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0,   K = R⁻¹ Bᵀ X,   u = −K x.
// Method: the Hamiltonian H = [A, −B R⁻¹ Bᵀ; −Q, −Aᵀ]; its matrix sign
// S = sign(H) by the scaled Newton iteration Z ← ½(Z/c + c Z⁻¹),
// c = |det Z|^{1/2N} (Roberts 1971, Byers 1987); the stable invariant subspace
// is null(S + I), so X solves [S₁₂; S₂₂ + I] X = −[S₁₁ + I; S₂₁] (least
// squares); then Newton–Kleinman steps refine X on the Lyapunov equation
// (A − BK)ᵀ X + X (A − BK) + Q + Kᵀ R K = 0 (Kronecker form, small N).
// Preconditions: (A, B) stabilisable, (Q^{1/2}, A) detectable, Q = Qᵀ ≥ 0,
// R = Rᵀ > 0. Output `ok` is false when they fail (no stabilising solution),
// never an exception. Configuration-time code: uses Eigen, double only,
// fixed sizes, not for a real-time loop.
#pragma once

#include <cmath>

#include <Eigen/Dense>

namespace dcservo {

template <int N, int M>
struct CareSolution {
  Eigen::Matrix<double, N, N> x = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, M, N> k = Eigen::Matrix<double, M, N>::Zero();
  /// ‖AᵀX + XA − XBR⁻¹BᵀX + Q‖_F relative to the terms that cancel in it:
  /// / max(1, ‖Q‖_F + 2‖AᵀX‖_F + ‖XBR⁻¹BᵀX‖_F) (a large X makes ‖Q‖ alone too strict).
  double relative_residual = 0.0;
  /// Largest real part of the closed-loop eigenvalues of A − BK.
  double closed_loop_max_real = 0.0;
  bool ok = false;
};

template <int N, int M>
CareSolution<N, M> solve_care(const Eigen::Matrix<double, N, N>& a,
                              const Eigen::Matrix<double, N, M>& b,
                              const Eigen::Matrix<double, N, N>& q,
                              const Eigen::Matrix<double, M, M>& r) {
  using MatN = Eigen::Matrix<double, N, N>;
  using Mat2N = Eigen::Matrix<double, 2 * N, 2 * N>;
  CareSolution<N, M> out;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> r_llt(r);
  if (r_llt.info() != Eigen::Success) return out;
  const MatN g = b * r_llt.solve(b.transpose());

  Mat2N z;
  z << a, -g, -q, -a.transpose();
  for (int it = 0; it < 200; ++it) {
    Eigen::PartialPivLU<Mat2N> lu(z);
    const double det = std::abs(lu.determinant());
    if (!(det > 0.0) || !std::isfinite(det)) return out;  // eigenvalue on the imaginary axis
    const double c = std::pow(det, 1.0 / (2.0 * N));
    const Mat2N next = 0.5 * (z / c + c * lu.inverse());
    const double change = (next - z).template lpNorm<1>();
    z = next;
    if (change <= 1e-13 * z.template lpNorm<1>()) break;
  }
  Eigen::Matrix<double, 2 * N, N> lhs, rhs;
  lhs << z.topRightCorner(N, N), z.bottomRightCorner(N, N) + MatN::Identity();
  rhs << z.topLeftCorner(N, N) + MatN::Identity(), z.bottomLeftCorner(N, N);
  MatN x = lhs.colPivHouseholderQr().solve(-rhs);
  x = 0.5 * (x + x.transpose()).eval();

  // Newton–Kleinman refinement.
  using Kron = Eigen::Matrix<double, N * N, N * N>;
  for (int it = 0; it < 3; ++it) {
    const Eigen::Matrix<double, M, N> k = r_llt.solve(b.transpose() * x);
    const MatN acl = a - b * k;
    const MatN rhs_l = -(q + k.transpose() * r * k);
    Kron op = Kron::Zero();
    // vec(Aclᵀ X + X Acl) = (I ⊗ Aclᵀ + Aclᵀ ⊗ I) vec(X), column-major vec.
    for (int j = 0; j < N; ++j) {
      op.block(j * N, j * N, N, N) += acl.transpose();
      for (int i = 0; i < N; ++i) op.block(i * N, j * N, N, N) += acl(j, i) * MatN::Identity();
    }
    const Eigen::Matrix<double, N * N, 1> vx =
        op.fullPivLu().solve(Eigen::Map<const Eigen::Matrix<double, N * N, 1>>(rhs_l.data()));
    MatN refined = Eigen::Map<const MatN>(vx.data());
    refined = 0.5 * (refined + refined.transpose()).eval();
    if (!refined.allFinite()) break;
    x = refined;
  }
  out.x = x;
  out.k = r_llt.solve(b.transpose() * x);
  const MatN residual = a.transpose() * x + x * a - x * g * x + q;
  const double terms = q.norm() + 2.0 * (a.transpose() * x).norm() + (x * g * x).norm();
  out.relative_residual = residual.norm() / std::max(1.0, terms);
  const Eigen::EigenSolver<MatN> eig(a - b * out.k);
  out.closed_loop_max_real = eig.eigenvalues().real().maxCoeff();
  out.ok = x.allFinite() && out.closed_loop_max_real < 0.0 && out.relative_residual < 1e-10;
  return out;
}

/// LQR gain of the paper's error model A_e = [0 1; 0 −A_n], B_e = [0; −B_n]
/// with Q = diag(q₁, q₂), scalar R. Returns the CARE solution; K = solution.k.
inline CareSolution<2, 1> paper_error_model_lqr(double nominal_a_per_s, double nominal_b,
                                                double q_angle, double q_velocity,
                                                double r_weight) {
  Eigen::Matrix2d a;
  a << 0.0, 1.0, 0.0, -nominal_a_per_s;
  Eigen::Matrix<double, 2, 1> b(0.0, -nominal_b);
  Eigen::Matrix2d q = Eigen::Vector2d(q_angle, q_velocity).asDiagonal();
  Eigen::Matrix<double, 1, 1> r;
  r << r_weight;
  return solve_care<2, 1>(a, b, q, r);
}

}  // namespace dcservo
