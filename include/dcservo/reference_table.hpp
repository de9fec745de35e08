// dcservo/reference_table.hpp — a recorded reference (docs/model.md §3,
// "Recorded references"): rows (t_i, θ_i, ω_i) joined by cubic Hermite
// interpolation.
//
// On [t_i, t_{i+1}], h = t_{i+1} − t_i, s = (t − t_i)/h:
//   θ(t) = h00(s) θ_i + h10(s) h ω_i + h01(s) θ_{i+1} + h11(s) h ω_{i+1}
//   h00 = 2s³ − 3s² + 1, h10 = s³ − 2s² + s, h01 = −2s³ + 3s², h11 = s³ − s²
// and ω_d, ω̇_d its first and second derivatives in t (ω̇_d jumps at the rows).
// Without a velocity column, ω_i is the three-point derivative
//   ω_i = (h_{i−1} δ_i + h_i δ_{i−1}) / (h_{i−1} + h_i),  δ_i = (θ_{i+1} − θ_i)/h_i
// (one-sided secant at the ends). Error bound: with exact ω_i,
// |θ − θ_true| ≤ h⁴/384·max|θ⁽⁴⁾|; with the three-point ω_i (even rows) add
// 2·(4/27)·h·h²/6·max|θ⁽³⁾|. Before t_0 the reference holds θ_0, after the
// last row the last angle, both at rest.
// Preconditions: t strictly increasing, finite values (the loader checks,
// naming the row). Evaluation: binary search, noexcept, no heap.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

#include "dcservo/inline.hpp"

namespace dcservo {

struct TablePoint {
  double t_s = 0.0, angle_rad = 0.0, velocity_rad_per_s = 0.0;
  friend bool operator==(const TablePoint&, const TablePoint&) = default;
};

/// Fills the velocities of `rows` by the three-point derivative (for a table without that column).
inline void estimate_table_velocities(std::span<TablePoint> rows) noexcept {
  const std::size_t n = rows.size();
  if (n < 2) {
    if (n == 1) rows[0].velocity_rad_per_s = 0.0;
    return;
  }
  const auto slope = [&](std::size_t i) {
    return (rows[i + 1].angle_rad - rows[i].angle_rad) / (rows[i + 1].t_s - rows[i].t_s);
  };
  rows[0].velocity_rad_per_s = slope(0);
  rows[n - 1].velocity_rad_per_s = slope(n - 2);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = rows[i].t_s - rows[i - 1].t_s, h1 = rows[i + 1].t_s - rows[i].t_s;
    rows[i].velocity_rad_per_s = (h0 * slope(i) + h1 * slope(i - 1)) / (h0 + h1);
  }
}

struct TableValue {
  double angle_rad = 0.0, velocity_rad_per_s = 0.0, acceleration_rad_per_s2 = 0.0;
};

[[nodiscard]] DCSERVO_NOINLINE inline TableValue evaluate_table(std::span<const TablePoint> rows, double t_s) noexcept {
  if (rows.empty()) return {};
  if (!(t_s > rows.front().t_s)) return {rows.front().angle_rad, 0.0, 0.0};
  if (!(t_s < rows.back().t_s)) return {rows.back().angle_rad, 0.0, 0.0};
  const auto after = std::upper_bound(rows.begin(), rows.end(), t_s,
                                      [](double t, const TablePoint& p) { return t < p.t_s; });
  const TablePoint& p0 = *(after - 1);
  const TablePoint& p1 = *after;
  const double h = p1.t_s - p0.t_s, s = (t_s - p0.t_s) / h;
  const double s2 = s * s, s3 = s2 * s;
  const double m0 = h * p0.velocity_rad_per_s, m1 = h * p1.velocity_rad_per_s;
  const double theta = (2 * s3 - 3 * s2 + 1) * p0.angle_rad + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1.angle_rad +
                       (s3 - s2) * m1;
  const double dtheta =
      ((6 * s2 - 6 * s) * p0.angle_rad + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1.angle_rad + (3 * s2 - 2 * s) * m1) / h;
  const double ddtheta =
      ((12 * s - 6) * p0.angle_rad + (6 * s - 4) * m0 + (-12 * s + 6) * p1.angle_rad + (6 * s - 2) * m1) / (h * h);
  return {theta, dtheta, ddtheta};
}

}  // namespace dcservo
