// dcservo/robust/least_squares.hpp — the least-squares core of the robust
// estimator: directional forgetting, bounded information and projection
// (docs/robust-estimation.md, "Update").
//
// Parameters θ = [A, B, d] (A [1/s], B [rad/s²/V], d [rad/s²]), information
// R (3×3), prior R₀ = diag(1/P₀). For a regressor φ and a (clipped) prediction
// error ε = y − φᵀθ̂:
//   r = φᵀR⁻¹φ;   R ← R + (1 − (1 − λ)/r) φφᵀ     (Kulhavý: forget only along φ)
//   if tr R > tr_max:  R ← R·tr_max/tr R
//   θ̂ ← Π(θ̂ + R⁻¹φ ε),   Π clips θ̂ to [lower, upper] element by element
// so wᵀRw is unchanged for w ⊥ φ, tr R ≤ tr_max, and R stays positive
// definite: every new R is checked by an LDLᵀ solve and a failed one is
// rejected (P = R⁻¹ finite and bounded for ever). If forgetting made R
// indefinite by rounding, the plain update R + φφᵀ is tried instead.
// forget_scale (an inertia change scales A and B alike, A/B does not depend
// on J), with E = R − R₀, u = θ̂ = [Â, B̂, 0] and φ₃ = 0 (the decoupled
// regression):  E ← E − E u uᵀ E/(uᵀ E u) = det(E_AB)/(uᵀ E u) · w wᵀ, w = [B̂, −Â]
// (E u = 0 afterwards; what E knew of A/B stays). It falls back to R = R₀ if
// uᵀEu ≤ 0 or if rounding leaves less than half of R₀'s share along u.
// Inputs: φ (units of θ's regressors), ε [rad/s²]. noexcept, no allocation.
// Preconditions: 0 < λ ≤ 1, P₀ > 0, lower ≤ upper, tr_max > 0.
#pragma once

#include <array>
#include <cmath>

namespace dcservo::robust {

template <typename Scalar>
struct LeastSquaresSettings {
  std::array<Scalar, 3> initial_estimate{};    // θ̂(0)
  std::array<Scalar, 3> prior_covariance{};    // P₀ (diagonal prior)
  Scalar directional_forgetting{};             // λ
  Scalar information_trace_max{};              // tr_max
  std::array<Scalar, 3> lower{}, upper{};      // the box of Π
};

template <typename Scalar>
class DirectionalLeastSquares {
 public:
  using Vector = std::array<Scalar, 3>;
  using Matrix = std::array<std::array<Scalar, 3>, 3>;

  DirectionalLeastSquares() = default;
  explicit DirectionalLeastSquares(const LeastSquaresSettings<Scalar>& s) noexcept : s_(s) { reset(); }

  /// θ̂ = Π(θ̂(0)), R = R₀.
  void reset() noexcept {
    theta_ = s_.initial_estimate;
    project();
    for (int i = 0; i < 3; ++i) prior_[i] = Scalar(1) / s_.prior_covariance[i];
    reset_information();
  }
  /// φᵀθ̂.
  [[nodiscard]] Scalar predict(const Vector& phi) const noexcept { return dot(phi, theta_); }
  /// One update with the error ε = y − φᵀθ̂ (already screened). False (nothing
  /// changed) if an information matrix was not positive definite or θ̂ not finite.
  bool update(const Vector& phi, Scalar error) noexcept {
    Vector p_phi{};
    if (!solve(information_, phi, p_phi)) return false;
    const Scalar r = dot(phi, p_phi);
    Scalar keep = Scalar(1);
    if (r > Scalar(0) && std::isfinite(r)) keep = Scalar(1) - (Scalar(1) - s_.directional_forgetting) / r;
    Matrix e = information_;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e[i][j] += keep * phi[i] * phi[j];
    symmetrise(e);
    Vector gain{};
    if (!solve(e, phi, gain)) {  // lost definiteness by rounding: plain update
      e = information_;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) e[i][j] += phi[i] * phi[j];
      symmetrise(e);
      if (!solve(e, phi, gain)) return false;
    }
    const Scalar trace = e[0][0] + e[1][1] + e[2][2];
    if (trace > s_.information_trace_max) {
      const Scalar scale = s_.information_trace_max / trace;
      for (auto& row : e)
        for (auto& x : row) x *= scale;
      if (!solve(e, phi, gain)) return false;
    }
    Vector next = theta_;
    for (int i = 0; i < 3; ++i) next[i] += gain[i] * error;
    for (Scalar x : next)
      if (!std::isfinite(x)) return false;
    information_ = e;
    theta_ = next;
    project();
    update_covariance();
    return true;
  }
  /// R = R₀ (θ̂ kept).
  void reset_information() noexcept {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) information_[i][j] = i == j ? prior_[i] : Scalar(0);
    update_covariance();
  }
  /// E = R − R₀ forgets what it knew along θ̂ and keeps the rest (header comment).
  void forget_scale() noexcept {
    const Scalar a = theta_[0], b = theta_[1];
    const Scalar e00 = information_[0][0] - prior_[0], e11 = information_[1][1] - prior_[1];
    const Scalar e01 = information_[0][1];
    const Scalar ueu = a * a * e00 + Scalar(2) * a * b * e01 + b * b * e11;
    const Scalar det = e00 * e11 - e01 * e01;
    const Scalar c = det > Scalar(0) ? det / ueu : Scalar(0);
    if (!(ueu > Scalar(0)) || !std::isfinite(c)) {
      reset_information();
      return;
    }
    Matrix r = information_;
    r[0][0] = prior_[0] + c * b * b;
    r[1][1] = prior_[1] + c * a * a;
    r[0][1] = r[1][0] = -c * a * b;
    // what is left along u must not fall below half the prior's share (rounding, float, huge E)
    const Scalar left = a * a * r[0][0] + Scalar(2) * a * b * r[0][1] + b * b * r[1][1];
    const Scalar prior_left = a * a * prior_[0] + b * b * prior_[1];
    Vector probe{};
    if (!(left >= Scalar(0.5) * prior_left) || !solve(r, Vector{Scalar(1), Scalar(1), Scalar(1)}, probe)) {
      reset_information();
      return;
    }
    information_ = r;
    update_covariance();
  }

  /// θ̂ = [Â, B̂, d̂ of the regression].
  [[nodiscard]] const Vector& estimate() const noexcept { return theta_; }
  [[nodiscard]] const Matrix& information() const noexcept { return information_; }
  /// diag R₀ = 1/P₀.
  [[nodiscard]] const Vector& prior_information() const noexcept { return prior_; }
  /// Diagonal of P = R⁻¹.
  [[nodiscard]] const Vector& covariance_diagonal() const noexcept { return covariance_; }

  /// Solves r x = b for the symmetric positive definite 3×3 r by LDLᵀ (false if not SPD).
  static bool solve(const Matrix& r, const Vector& b, Vector& x) noexcept {
    const Scalar d0 = r[0][0];
    if (!(d0 > Scalar(0))) return false;
    const Scalar l10 = r[1][0] / d0, l20 = r[2][0] / d0;
    const Scalar d1 = r[1][1] - l10 * l10 * d0;
    if (!(d1 > Scalar(0))) return false;
    const Scalar l21 = (r[2][1] - l20 * l10 * d0) / d1;
    const Scalar d2 = r[2][2] - l20 * l20 * d0 - l21 * l21 * d1;
    if (!(d2 > Scalar(0))) return false;
    const Scalar z0 = b[0], z1 = b[1] - l10 * z0, z2 = b[2] - l20 * z0 - l21 * z1;
    const Scalar x2 = z2 / d2;
    const Scalar x1 = z1 / d1 - l21 * x2;
    const Scalar x0 = z0 / d0 - l10 * x1 - l20 * x2;
    x = {x0, x1, x2};
    return std::isfinite(x0) && std::isfinite(x1) && std::isfinite(x2);
  }

 private:
  static Scalar dot(const Vector& a, const Vector& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  static void symmetrise(Matrix& m) noexcept {
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) m[i][j] = m[j][i] = Scalar(0.5) * (m[i][j] + m[j][i]);
  }
  void project() noexcept {
    for (int i = 0; i < 3; ++i) theta_[i] = theta_[i] < s_.lower[i] ? s_.lower[i] : (theta_[i] > s_.upper[i] ? s_.upper[i] : theta_[i]);
  }
  void update_covariance() noexcept {
    for (int i = 0; i < 3; ++i) {
      Vector unit{Scalar(0), Scalar(0), Scalar(0)};
      unit[i] = Scalar(1);
      Vector column{};
      covariance_[i] = solve(information_, unit, column) ? column[i] : Scalar(1) / prior_[i];
    }
  }

  LeastSquaresSettings<Scalar> s_{};
  Vector theta_{}, prior_{}, covariance_{};
  Matrix information_{};
};

}  // namespace dcservo::robust
