// dcservo/hybrid_zoh.hpp — the exact zero-order-hold machinery of a piecewise
// linear plant (docs/model.md §1, "Hybrid exact integration").
//
// A piecewise-linear plant is a set of modes. In mode m the state x (here
// [ω, i]) obeys an affine linear ODE with the input held over the sample:
//
//   ż = F_m z,  z = [x, v, 1]   (v and 1 constant: rows of zeros in F_m)
//
// so over a piece of length h the exact solution is z(h) = e^{F_m h} z(0),
// and the energy integrals over the piece are quadratic forms zᵀ W z
// (Van Loan's block exponential). `mode_coefficients` computes, for one
// generator and one length, the rows every mode uses: x⁺, Δθ = ∫ω, Δq = ∫i,
// and the Gramians W_R = R ∫ e^{Fᵀt} e_i e_iᵀ e^{Ft} dt, W_b = b ∫ … e_ω e_ωᵀ ….
//
// The mode interface (what a mode supplies to the integrator of dc_motor.hpp;
// friction gives slide+, slide−, stick; backlash contact/gap, a driver current
// limit or a two-mass compliant gear plug in the same way):
//   1. generator F_m (affine: the mode's constant torques in the last column);
//   2. entry rule: the mode a state is in at the start of a sample (at ω = 0:
//      stuck while |k_t i − τ_load| ≤ τ_s, else sliding with the torque);
//   3. guards g(t): scalars on the closed-form solution whose sign change ends
//      the mode (slide±: ω reaching 0; stick: k_t i − τ_load leaving ±τ_s;
//      later: a gap closing, |i| reaching the limit), with the instants where
//      dg/dt = 0 (`AffineFlow2::extrema`), so that g is monotone between them
//      and a bracket exists in the first monotone segment that changes sign;
//   4. successor and reset at the event (ω := 0 when slide ends; the next
//      mode from the driving torque there), carried explicitly, never
//      re-derived from the rounded state;
//   5. energy rule: which accumulators a piece adds to (Coulomb τ_c·|Δθ| while
//      sliding; none of friction or load work while stuck).
// The integrator is the same for all modes: full-sample coefficients cached
// per mode; an event is located on the closed form by `bracketed_event` in
// double (also when Scalar is float) to kEventTolerance·Ts; the sample is
// split there and each piece advanced by the closed form of its own length
// (`AffineFlow2`: state, Δθ, Δq from scalar exponentials; the Gramians from
// `mode_coefficients` of that length only when the energy balance is kept),
// so exponentials of partial length are computed only at events; at most
// kMaxEventsPerSample events per sample, then the sample ends in its mode.
// Everything here is noexcept, allocation-free, fixed size.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "dcservo/matrix_exponential.hpp"

namespace dcservo {

/// Up to this ‖F‖₁·h a Gramian comes from one Van Loan exponential (quadratic_integral).
inline constexpr double kDirectGramianNorm = 16.0;
/// Events are located to this fraction of the sample time (the contract asks 1e-9).
inline constexpr double kEventTolerance = 1e-12;
/// A sample is split at most this many times; beyond that it ends in its mode.
inline constexpr int kMaxEventsPerSample = 16;

/// W = ∫₀^h e^{Fᵀt} Q e^{Ft} dt, so that ∫₀^h z(t)ᵀ Q z(t) dt = z(0)ᵀ W z(0) along ż = F z.
/// Van Loan: e^{[−Fᵀ, Q; 0, F]h} = [·, G; 0, e^{Fh}] and W = (e^{Fh})ᵀ G. The −Fᵀ block grows
/// like e^{‖F‖h} (an electrical pole R/L·h ≈ 709 overflows, digits are lost long before): for
/// ‖F‖₁·h > kDirectGramianNorm, W is computed at h/2^s with ‖F‖₁·h/2^s ≤ 1 and doubled s times,
///   W(2h) = W(h) + e^{Fᵀh} W(h) e^{Fh},
/// which stays accurate and finite for any h when F is stable. False when not finite.
template <std::size_t N>
[[nodiscard]] bool quadratic_integral(const SquareMatrix<N>& f, const SquareMatrix<N>& q, double h,
                                      SquareMatrix<N>& w) noexcept {
  auto van_loan = [&](double hh, SquareMatrix<N>& g, SquareMatrix<N>& phi) {
    SquareMatrix<2 * N> c{};
    for (std::size_t n = 0; n < N; ++n)
      for (std::size_t m = 0; m < N; ++m) {
        c[n][m] = -f[m][n] * hh;
        c[N + n][N + m] = f[n][m] * hh;
        if (q[n][m] != 0.0) c[n][N + m] = q[n][m] * hh;
      }
    const auto e = matrix_exponential(c);
    if (!e.ok) return false;
    for (std::size_t n = 0; n < N; ++n)
      for (std::size_t m = 0; m < N; ++m) {
        double sum = 0.0;
        for (std::size_t k = 0; k < N; ++k) sum += e.value[N + k][N + n] * e.value[k][N + m];
        g[n][m] = sum;
        phi[n][m] = e.value[N + n][N + m];
      }
    return true;
  };
  SquareMatrix<N> phi{};
  double norm = 0.0;  // ‖F‖₁·h
  for (std::size_t m = 0; m < N; ++m) {
    double sum = 0.0;
    for (std::size_t n = 0; n < N; ++n) sum += std::abs(f[n][m]) * h;
    norm = sum > norm ? sum : norm;
  }
  bool ok = norm <= kDirectGramianNorm && van_loan(h, w, phi);
  if (!ok) {
    int halvings = 0;  // ‖F‖₁·h ≤ 1: no growth, no cancellation in the Van Loan blocks
    while (std::ldexp(norm, -halvings) > 1.0 && halvings < kMaxSquarings) ++halvings;
    if (!van_loan(std::ldexp(h, -halvings), w, phi)) return false;
    for (int n = 0; n < halvings; ++n) {
      const SquareMatrix<N> grown = detail::multiply(detail::transpose(phi), detail::multiply(w, phi));
      for (std::size_t a = 0; a < N; ++a)
        for (std::size_t c = 0; c < N; ++c) w[a][c] += grown[a][c];
      phi = detail::multiply(phi, phi);
    }
  }
  for (std::size_t n = 0; n < N; ++n)
    for (std::size_t m = 0; m < N; ++m)
      if (!std::isfinite(w[n][m])) return false;
  return true;
}

/// Exact ZOH coefficients of one mode over one length h (see the header comment).
/// Every row acts on z = [ω, i, v, 1].
template <typename Scalar>
struct ZohCoefficients {
  using Row = std::array<Scalar, 4>;
  Row velocity{}, current{}, angle{}, charge{};  // ω⁺, i⁺, Δθ, Δq
  std::array<Row, 4> resistive{}, friction{};    // W_R, W_b (symmetric)
  Scalar load_torque_nm = Scalar(0);
  bool has_friction = false;  // b ≠ 0
  bool ok = false;
};

/// Coefficients of ż = F₄ z over [0, h]; Gramians only when `gramians` (R weights W_R, b weights W_b).
template <typename Scalar>
[[nodiscard]] ZohCoefficients<Scalar> mode_coefficients(const SquareMatrix<4>& f4, double r, double b, double h,
                                                        bool gramians) noexcept {
  ZohCoefficients<Scalar> out;
  const double ts = h;
  // F₆ on [ω, i, v, 1, θ, q]: θ' = ω, q' = i.
  SquareMatrix<6> f6{};
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t m = 0; m < 4; ++m) f6[n][m] = f4[n][m] * ts;
  f6[4][0] = ts;
  f6[5][1] = ts;
  const auto e6 = matrix_exponential(f6);
  if (!e6.ok) return out;
  for (std::size_t m = 0; m < 4; ++m) {
    out.velocity[m] = Scalar(e6.value[0][m]);
    out.current[m] = Scalar(e6.value[1][m]);
    out.angle[m] = Scalar(e6.value[4][m]);
    out.charge[m] = Scalar(e6.value[5][m]);
  }
  out.has_friction = b != 0.0;
  if (!gramians) {
    out.ok = true;
    return out;
  }
  auto gramian = [&](std::size_t index, double weight, std::array<typename ZohCoefficients<Scalar>::Row, 4>& w) {
    SquareMatrix<4> q{}, g{};
    q[index][index] = 1.0;
    if (!quadratic_integral(f4, q, ts, g)) return false;
    for (std::size_t n = 0; n < 4; ++n)
      for (std::size_t m = 0; m < 4; ++m) w[n][m] = Scalar(weight * g[n][m]);
    return true;
  };
  if (!gramian(1, r, out.resistive)) return out;
  if (out.has_friction && !gramian(0, b, out.friction)) return out;
  out.ok = true;
  return out;
}

/// Closed form of the affine 2-state flow ẋ = A x + u (A Hurwitz, det A ≠ 0) from x₀:
///   x(t) = x∞ + e^{At}(x₀ − x∞),  x∞ = −A⁻¹u,
///   e^{At} = c(t) I + s(t)(A − μI),  μ = tr A/2,  δ² = μ² − det A,
///   δ² > 0: c = (e^{λ₁t} + e^{λ₂t})/2, s = e^{λ₁t}(1 − e^{−2δt})/(2δ)  (λ₁,₂ = μ ± δ ≤ 0: no overflow);
///   δ² < 0: c = e^{μt} cos νt, s = e^{μt} sin(νt)/ν, ν² = −δ²;  δ² = 0: c = e^{μt}, s = t e^{μt}.
/// Component 0 (ω) and its extrema (the zeros of ω̇ = [e^{At} A(x₀ − x∞)]₀) are what the guards need.
struct AffineFlow2 {
  double a00 = 0, a01 = 0, a10 = 0, a11 = 0;
  double mu = 0, disc = 0, root = 0;  // root = δ (disc > 0) or ν (disc < 0)
  double inf0 = 0, inf1 = 0;          // x∞
  double e0 = 0, e1 = 0;              // x₀ − x∞
  double x0 = 0, x1 = 0;              // x₀
  double p = 0, q = 0;                // ω̇(t) = c(t) p + s(t) q
  double pc = 0, qc = 0;              // di/dt(t) = c(t) pc + s(t) qc
  double pa = 0, qa = 0;              // ω̈(t) = c(t) pa + s(t) qa

  AffineFlow2(const SquareMatrix<4>& f4, double omega0, double current0, double v) noexcept
      : a00(f4[0][0]), a01(f4[0][1]), a10(f4[1][0]), a11(f4[1][1]), x0(omega0), x1(current0) {
    const double u0 = f4[0][2] * v + f4[0][3], u1 = f4[1][2] * v + f4[1][3];
    const double det = a00 * a11 - a01 * a10;
    inf0 = -(a11 * u0 - a01 * u1) / det;
    inf1 = -(-a10 * u0 + a00 * u1) / det;
    e0 = omega0 - inf0;
    e1 = current0 - inf1;
    mu = 0.5 * (a00 + a11);
    const double half = 0.5 * (a00 - a11);
    disc = half * half + a01 * a10;
    root = std::sqrt(std::abs(disc));
    const double y0 = a00 * e0 + a01 * e1, y1 = a10 * e0 + a11 * e1;  // ẋ(0)
    p = y0;
    q = (a00 - mu) * y0 + a01 * y1;
    pc = y1;
    qc = a10 * y0 + (a11 - mu) * y1;
    // ẍ(t) = A ẋ(t): the first row of A applied to (p, pc) and (q, qc).
    pa = a00 * p + a01 * pc;
    qa = a00 * q + a01 * qc;
  }
  void cs(double t, double& c, double& s) const noexcept {
    if (disc > 0.0) {
      const double e_1 = std::exp((mu + root) * t), e_2 = std::exp((mu - root) * t);
      c = 0.5 * (e_1 + e_2);
      // (e₁ − e₂)/(2δ) cancels only for small δt; there e₁(1 − e^{−2δt}) by expm1.
      s = root * t > 0.25 ? (e_1 - e_2) / (2.0 * root) : -e_1 * std::expm1(-2.0 * root * t) / (2.0 * root);
    } else if (disc < 0.0) {
      const double g = std::exp(mu * t);
      c = g * std::cos(root * t);
      s = g * std::sin(root * t) / root;
    } else {
      c = std::exp(mu * t);
      s = t * c;
    }
  }
  [[nodiscard]] double velocity(double t) const noexcept {
    double c, s;
    cs(t, c, s);
    return inf0 + c * e0 + s * ((a00 - mu) * e0 + a01 * e1);
  }
  /// ω(t), ω̇(t) = c(t) p + s(t) q and ω̈(t) = c(t) pa + s(t) qa from one evaluation of c and s
  /// (what a Halley step needs).
  void velocity_rate_acceleration(double t, double& omega, double& rate, double& acceleration) const noexcept {
    double c, s;
    cs(t, c, s);
    omega = inf0 + c * e0 + s * ((a00 - mu) * e0 + a01 * e1);
    rate = c * p + s * q;
    acceleration = c * pa + s * qa;
  }
  [[nodiscard]] double current(double t) const noexcept {
    double c, s;
    cs(t, c, s);
    return inf1 + c * e1 + s * (a10 * e0 + (a11 - mu) * e1);
  }
  /// ∫₀^t x dt = x∞ t + A⁻¹(e^{At} − I)(x₀ − x∞), with e^{At} − I = (c − 1) I + s (A − μI) and c − 1
  /// formed by expm1 (no cancellation for small t): Δθ = ∫ω and Δq = ∫i over a piece.
  void integral(double t, double& angle, double& charge) const noexcept {
    double c1, s;  // c − 1, s
    if (disc > 0.0) {
      const double e_1 = std::exp((mu + root) * t);
      c1 = 0.5 * (std::expm1((mu + root) * t) + std::expm1((mu - root) * t));
      s = -e_1 * std::expm1(-2.0 * root * t) / (2.0 * root);
    } else if (disc < 0.0) {
      const double g = std::exp(mu * t), half = std::sin(0.5 * root * t);
      c1 = std::expm1(mu * t) * std::cos(root * t) - 2.0 * half * half;
      s = g * std::sin(root * t) / root;
    } else {
      c1 = std::expm1(mu * t);
      s = t * std::exp(mu * t);
    }
    const double d0 = c1 * e0 + s * ((a00 - mu) * e0 + a01 * e1);  // (e^{At} − I)(x₀ − x∞)
    const double d1 = c1 * e1 + s * (a10 * e0 + (a11 - mu) * e1);
    const double det = a00 * a11 - a01 * a10;
    angle = inf0 * t + (a11 * d0 - a01 * d1) / det;
    charge = inf1 * t + (-a10 * d0 + a00 * d1) / det;
  }
  /// The whole piece at t: ω, i, Δθ = ∫ω and Δq = ∫i, from one set of exponentials (those of
  /// `velocity`, `current` and `integral` together: c − 1 and the e^{λt} − 1 by expm1).
  void at(double t, double& omega, double& current_a, double& angle, double& charge) const noexcept {
    double c1, s;  // c − 1, s
    if (disc > 0.0) {
      const double m1 = std::expm1((mu + root) * t), m2 = std::expm1((mu - root) * t);
      const double e_1 = 1.0 + m1, e_2 = 1.0 + m2;
      c1 = 0.5 * (m1 + m2);
      s = root * t > 0.25 ? (e_1 - e_2) / (2.0 * root) : -e_1 * std::expm1(-2.0 * root * t) / (2.0 * root);
    } else if (disc < 0.0) {
      const double em1 = std::expm1(mu * t), ph = root * t, half = std::sin(0.5 * ph);
      c1 = em1 * std::cos(ph) - 2.0 * half * half;
      s = (1.0 + em1) * std::sin(ph) / root;
    } else {
      const double em1 = std::expm1(mu * t);
      c1 = em1;
      s = t * (1.0 + em1);
    }
    const double k0 = (a00 - mu) * e0 + a01 * e1, k1 = a10 * e0 + (a11 - mu) * e1;
    const double d0 = c1 * e0 + s * k0, d1 = c1 * e1 + s * k1;  // (e^{At} − I)(x₀ − x∞)
    omega = x0 + d0;
    current_a = x1 + d1;
    const double det = a00 * a11 - a01 * a10;
    angle = inf0 * t + (a11 * d0 - a01 * d1) / det;
    charge = inf1 * t + (-a10 * d0 + a00 * d1) / det;
  }
  /// The zeros of ω̇ in (0, h), ascending, at most `out.size()`; returns their count.
  template <std::size_t N>
  int extrema(double h, std::array<double, N>& out) const noexcept {
    return zeros_of_rate(p, q, h, out);
  }
  /// The zeros of di/dt in (0, h), ascending (the current guard of a driver limit).
  template <std::size_t N>
  int current_extrema(double h, std::array<double, N>& out) const noexcept {
    return zeros_of_rate(pc, qc, h, out);
  }
  /// The zeros in (0, h) of c(t) p + s(t) q (a component's rate), ascending.
  template <std::size_t N>
  int zeros_of_rate(double rp, double rq, double h, std::array<double, N>& out) const noexcept {
    int n = 0;
    auto push = [&](double t) {
      if (t > 0.0 && t < h && n < int(N)) out[std::size_t(n++)] = t;
    };
    if (disc > 0.0) {
      // c p + s q = 0  ⇔  e^{2δt} = −(pδ − q)/(pδ + q)  (p, q: rp, rq)
      const double den = rp * root + rq, num = -(rp * root - rq);
      if (den != 0.0) {
        const double ratio = num / den;
        if (ratio > 1.0) push(std::log(ratio) / (2.0 * root));
      }
    } else if (disc < 0.0) {
      // p cos νt + (q/ν) sin νt = 0  ⇔  νt = atan2(−p, q/ν) + kπ
      constexpr double kPi = 3.14159265358979323846;
      double phase = std::atan2(-rp, rq / root);
      if (phase <= 0.0) phase += kPi;
      if (phase <= 0.0) phase += kPi;
      for (double t = phase / root; t < h && n < int(N); t += kPi / root) push(t);
    } else if (rq != 0.0) {
      push(-rp / rq);
    }
    return n;
  }
};

/// Bracketed root of a smooth event function g on [lo, hi] by safeguarded Halley steps:
/// `eval(t, g, dg, d2g)` gives g(t), g'(t) and g''(t); g < 0 (not escaped) at lo, g ≥ 0 (escaped)
/// at hi, with g_lo and g_hi their values (the first point is their false position). Each iterate
/// shrinks the bracket; the step t − 2 g g'/(2 g'² − g g'') that leaves it (or is not a number), or
/// one after which |g| did not halve, is replaced by bisection, and once a step is shorter than
/// tol/2 the next point is placed tol/2 across it, so the bracket closes from both sides. Returns
/// the escaped end hi with hi − lo ≤ tol. Near a simple root the error is cubed per step: ≈ 3–4
/// evaluations from Ts to 1e-12·Ts (Newton's squaring took ≈ 6, false position 10–20).
template <typename Eval>
[[nodiscard]] double halley_event(const Eval& eval, double lo, double hi, double g_lo, double g_hi,
                                  double tol) noexcept {
  if (!(g_lo < 0.0)) g_lo = -1e-300;
  if (!(g_hi >= 0.0)) g_hi = 1e-300;
  double t = (lo * g_hi - hi * g_lo) / (g_hi - g_lo), g_before = 0.0;
  for (int it = 0; it < 200 && hi - lo > tol; ++it) {
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    double g = 0.0, dg = 0.0, d2g = 0.0;
    eval(t, g, dg, d2g);
    if (g >= 0.0) {
      hi = t;
    } else {
      lo = t;
    }
    if (!(hi - lo > tol)) break;
    const bool slow = it > 0 && !(std::abs(g) <= 0.5 * g_before);  // |g| not halved: bisect
    g_before = std::abs(g);
    double next = t - 2.0 * g * dg / (2.0 * dg * dg - g * d2g);
    if (slow || !(next > lo && next < hi)) {
      next = 0.5 * (lo + hi);
    } else if (std::abs(next - t) < 0.5 * tol) {
      next = g >= 0.0 ? t - 0.5 * tol : t + 0.5 * tol;
    }
    t = next;
  }
  return hi;
}

/// Bracketed root of an event function on [lo, hi]: `escaped(t)` is false at lo and true at hi;
/// returns the smallest time found where it is true, with hi − lo ≤ tol (Illinois false position on
/// `value(t)`, bisection when the bracket does not halve). `value` is negative where not escaped.
template <typename Value, typename Escaped>
[[nodiscard]] double bracketed_event(const Value& value, const Escaped& escaped, double lo, double hi,
                                     double tol) noexcept {
  double flo = value(lo), fhi = value(hi);
  if (!(flo < 0.0)) flo = -1e-300;  // the end not escaped counts as below zero
  if (!(fhi >= 0.0)) fhi = 1e-300;
  int side = 0;
  for (int it = 0; it < 200 && hi - lo > tol; ++it) {
    const double width = hi - lo;
    double t = (lo * fhi - hi * flo) / (fhi - flo);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const double ft = value(t);
    if (escaped(t, ft)) {
      hi = t;
      fhi = ft >= 0.0 ? ft : 1e-300;
      if (side == -1) flo *= 0.5;
      side = -1;
    } else {
      lo = t;
      flo = ft < 0.0 ? ft : -1e-300;
      if (side == +1) fhi *= 0.5;
      side = +1;
    }
    if (it % 4 == 3 && hi - lo > 0.5 * width) {  // slow side: one bisection
      const double m = 0.5 * (lo + hi);
      const double fm = value(m);
      if (escaped(m, fm)) {
        hi = m;
        fhi = fm >= 0.0 ? fm : 1e-300;
      } else {
        lo = m;
        flo = fm < 0.0 ? fm : -1e-300;
      }
      side = 0;
    }
  }
  return hi;
}

}  // namespace dcservo
