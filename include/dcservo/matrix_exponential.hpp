// dcservo/matrix_exponential.hpp — e^M for small fixed-size matrices, in double.
//
//   e^M = (e^{M/2^s})^{2^s},   e^{X} ≈ D(X)⁻¹ N(X)  (diagonal Padé [6/6]),
//   N(X) = Σ_{k=0}^{6} c_k X^k,  D(X) = Σ (−1)^k c_k X^k,
//   c_k = (12−k)! 6! / (12! k! (6−k)!),
// with s the smallest integer making ‖M‖₁/2^s ≤ 1/2; the truncation error is
// then below 1e-16 relative (Higham, "The scaling and squaring method for the
// matrix exponential revisited", 2005). D is solved by Gaussian elimination
// with partial pivoting, never inverted.
// Used by dc_motor.hpp for the exact zero-order-hold discretisation; runs
// when parameters change, not per sample. Fixed sizes: no allocation,
// noexcept, bounded work (s ≤ kMaxSquarings). Output: `ok = false` when M is
// not finite, too large (‖M‖₁ > 2^kMaxSquarings / 2) or D is singular.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

namespace dcservo {

template <std::size_t N>
using SquareMatrix = std::array<std::array<double, N>, N>;

template <std::size_t N>
struct MatrixExponential {
  SquareMatrix<N> value{};
  bool ok = false;
};

namespace detail {

template <std::size_t N>
constexpr SquareMatrix<N> multiply(const SquareMatrix<N>& a, const SquareMatrix<N>& b) noexcept {
  SquareMatrix<N> c{};
  for (std::size_t r = 0; r < N; ++r)
    for (std::size_t k = 0; k < N; ++k) {
      const double ark = a[r][k];
      for (std::size_t j = 0; j < N; ++j) c[r][j] += ark * b[k][j];
    }
  return c;
}

template <std::size_t N>
constexpr SquareMatrix<N> transpose(const SquareMatrix<N>& a) noexcept {
  SquareMatrix<N> t{};
  for (std::size_t r = 0; r < N; ++r)
    for (std::size_t j = 0; j < N; ++j) t[j][r] = a[r][j];
  return t;
}

/// Solves D X = B in place (B becomes X). Returns false if D is singular.
template <std::size_t N>
bool solve_in_place(SquareMatrix<N> d, SquareMatrix<N>& b) noexcept {
  for (std::size_t col = 0; col < N; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < N; ++r)
      if (std::abs(d[r][col]) > std::abs(d[pivot][col])) pivot = r;
    if (!(std::abs(d[pivot][col]) > 0.0)) return false;
    if (pivot != col) {
      std::swap(d[pivot], d[col]);
      std::swap(b[pivot], b[col]);
    }
    for (std::size_t r = col + 1; r < N; ++r) {
      const double f = d[r][col] / d[col][col];
      if (f == 0.0) continue;
      for (std::size_t j = col; j < N; ++j) d[r][j] -= f * d[col][j];
      for (std::size_t j = 0; j < N; ++j) b[r][j] -= f * b[col][j];
    }
  }
  for (std::size_t col = N; col-- > 0;) {
    for (std::size_t j = 0; j < N; ++j) {
      double x = b[col][j];
      for (std::size_t k = col + 1; k < N; ++k) x -= d[col][k] * b[k][j];
      b[col][j] = x / d[col][col];
    }
  }
  return true;
}

}  // namespace detail

inline constexpr int kMaxSquarings = 60;

/// e^M by scaling and squaring with a [6/6] Padé approximant.
template <std::size_t N>
[[nodiscard]] MatrixExponential<N> matrix_exponential(const SquareMatrix<N>& m) noexcept {
  MatrixExponential<N> out;
  double norm = 0.0;  // ‖M‖₁: largest column sum
  for (std::size_t j = 0; j < N; ++j) {
    double sum = 0.0;
    for (std::size_t r = 0; r < N; ++r) sum += std::abs(m[r][j]);
    if (!(sum <= 1e300)) return out;  // non-finite
    norm = sum > norm ? sum : norm;
  }
  int s = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && s < kMaxSquarings) {
    scale *= 0.5;
    ++s;
  }
  if (norm * scale > 0.5) return out;
  SquareMatrix<N> x{};
  for (std::size_t r = 0; r < N; ++r)
    for (std::size_t j = 0; j < N; ++j) x[r][j] = m[r][j] * scale;

  constexpr std::array<double, 7> c{1.0, 1.0 / 2.0, 5.0 / 44.0, 1.0 / 66.0, 1.0 / 792.0, 1.0 / 15840.0,
                                    1.0 / 665280.0};
  SquareMatrix<N> numerator{}, denominator{}, power{};
  for (std::size_t r = 0; r < N; ++r) {
    numerator[r][r] = denominator[r][r] = power[r][r] = 1.0;
  }
  for (std::size_t k = 1; k < c.size(); ++k) {
    power = detail::multiply(power, x);
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    for (std::size_t r = 0; r < N; ++r)
      for (std::size_t j = 0; j < N; ++j) {
        numerator[r][j] += c[k] * power[r][j];
        denominator[r][j] += sign * c[k] * power[r][j];
      }
  }
  if (!detail::solve_in_place(denominator, numerator)) return out;
  for (int n = 0; n < s; ++n) numerator = detail::multiply(numerator, numerator);
  for (const auto& row : numerator)
    for (double v : row)
      if (!std::isfinite(v)) return out;
  out.value = numerator;
  out.ok = true;
  return out;
}

}  // namespace dcservo
