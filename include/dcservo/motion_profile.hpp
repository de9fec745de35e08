// dcservo/motion_profile.hpp — point-to-point moves through waypoints
// (docs/model.md §3, "Moves"): time-optimal rest-to-rest profiles within
// velocity, acceleration and (optionally) jerk limits, prepared once into a
// table of constant-jerk phases and evaluated analytically.
//
// A move of signed distance d = s·|d| with limits v, a (no jerk limit):
//   |d| ≥ v²/a: trapezoid, T = |d|/v + v/a (accelerate at a for v/a, cruise, decelerate)
//   |d| < v²/a: triangle,  T = 2√(|d|/a), peak velocity √(|d| a)
// With a jerk limit j (constant-jerk S-curve, seven phases +j, 0, −j, 0, −j, 0, +j):
//   T_j = jerk time, T_a = constant-acceleration time, T_v = cruise time,
//   T = 4 T_j + 2 T_a + T_v (move_duration_s below; the four cases by which
//   limit is reached are in shape_of).
// Each phase holds θ(τ) = θ₀ + ω₀τ + α₀τ²/2 + j τ³/6 for τ = t − t₀ ∈ [0, next t₀).
// Waypoint n (1-based segment n) starts when the previous dwell ends, moves
// to its angle and then dwells for dwell_s (the last one to the end of time).
// Output of evaluate_profile: θ_d [rad], ω_d [rad/s], ω̇_d [rad/s²] and the
// segment index (0 before the first phase; n during segment n).
// Preconditions: v > 0, a > 0, j ≥ 0 (0: no jerk limit), finite angles,
// dwell ≥ 0. Building writes into a caller-owned span (at most
// kPhasesPerWaypoint entries per waypoint); evaluation is noexcept, no heap.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dcservo/inline.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {

/// The limits of a move; a 0 in a waypoint's override means "the [reference] value".
struct MotionLimits {
  double max_velocity_rad_per_s = 0.0;
  double max_acceleration_rad_per_s2 = 0.0;
  double max_jerk_rad_per_s3 = 0.0;  // 0: no jerk limit (trapezoidal)
  friend bool operator==(const MotionLimits&, const MotionLimits&) = default;
};

constexpr auto fields(FieldsOf<MotionLimits>) noexcept {
  using P = MotionLimits;
  namespace r = ranges;
  return std::tuple{
      field("max_velocity_rad_per_s", &P::max_velocity_rad_per_s, "rad/s", r::nonnegative,
            "Velocity limit of the moves (required > 0 in [reference]; 0 in a waypoint: the [reference] value).",
            "move"),
      field("max_acceleration_rad_per_s2", &P::max_acceleration_rad_per_s2, "rad/s²", r::nonnegative,
            "Acceleration limit of the moves (required > 0 in [reference]; 0 in a waypoint: the [reference] "
            "value).",
            "move"),
      field("max_jerk_rad_per_s3", &P::max_jerk_rad_per_s3, "rad/s³", r::nonnegative,
            "Jerk limit: > 0 gives jerk-limited S-curves, 0 trapezoids (in a waypoint: 0 keeps the [reference] "
            "value).",
            "move"),
  };
}
static_assert(lists_every_member<MotionLimits>());

/// One [[reference.waypoint]]: where segment n ends, how long it dwells there,
/// and limits for the segment that ends at it.
struct Waypoint {
  double angle_rad = 0.0;
  double dwell_s = 0.0;
  MotionLimits limits{};
  friend bool operator==(const Waypoint&, const Waypoint&) = default;
};

constexpr auto fields(FieldsOf<Waypoint>) noexcept {
  using P = Waypoint;
  return std::tuple{
      field("angle_rad", &P::angle_rad, "rad", ranges::real, "Angle this segment moves to."),
      field("dwell_s", &P::dwell_s, "s", ranges::nonnegative,
            "Time held at the angle before the next segment starts (the last waypoint holds to the end)."),
      field("", &P::limits, "", ranges::real, "Limits of the segment that ends here."),
  };
}
static_assert(lists_every_member<Waypoint>());

/// One constant-jerk phase of a prepared profile.
struct ProfilePhase {
  double start_s = 0.0;
  double angle_rad = 0.0, velocity_rad_per_s = 0.0, acceleration_rad_per_s2 = 0.0, jerk_rad_per_s3 = 0.0;
  std::uint64_t segment = 0;
  friend bool operator==(const ProfilePhase&, const ProfilePhase&) = default;
};

/// Where segment n starts, arrives (the profile at rest at the target) and ends (the next starts).
struct SegmentTiming {
  std::uint64_t segment = 0;
  double start_s = 0.0, arrive_s = 0.0, end_s = 0.0;
  double from_rad = 0.0, target_rad = 0.0;
};

/// Durations of a rest-to-rest move: jerk time T_j, constant-acceleration
/// time T_a, cruise time T_v (T_j = 0 without a jerk limit).
struct MoveShape {
  double jerk_time_s = 0.0, accel_time_s = 0.0, cruise_time_s = 0.0;
  [[nodiscard]] double duration_s() const noexcept { return 4.0 * jerk_time_s + 2.0 * accel_time_s + cruise_time_s; }
};

/// The time-optimal shape for |d| with limits v, a, j (j = 0: trapezoid / triangle).
[[nodiscard]] inline MoveShape shape_of(double distance_rad, double v, double a, double j) noexcept {
  const double d = std::abs(distance_rad);
  MoveShape s;
  if (!(d > 0.0)) return s;
  if (!(j > 0.0)) {  // trapezoid or triangle
    if (d >= v * v / a) {
      s.accel_time_s = v / a;
      s.cruise_time_s = d / v - v / a;
    } else {
      s.accel_time_s = std::sqrt(d / a);
    }
    return s;
  }
  // Velocity v reached: with a reached (v ≥ a²/j) or not.
  double tj = v * j >= a * a ? a / j : std::sqrt(v / j);
  double ta = v * j >= a * a ? v / a - a / j : 0.0;
  const double accel_distance = v * (2.0 * tj + ta);  // accelerate and decelerate: mean velocity v/2 each
  if (d >= accel_distance) {
    s.jerk_time_s = tj;
    s.accel_time_s = ta;
    s.cruise_time_s = (d - accel_distance) / v;
    return s;
  }
  // Peak velocity below v: with a reached (d ≥ 2a³/j²), vp²/a + vp·a/j = d, or not, 2 j T_j³ = d.
  if (d >= 2.0 * a * a * a / (j * j)) {
    const double vp = 0.5 * a * (-a / j + std::sqrt(a * a / (j * j) + 4.0 * d / a));
    tj = a / j;
    ta = std::max(0.0, vp / a - a / j);
  } else {
    tj = std::cbrt(d / (2.0 * j));
    ta = 0.0;
  }
  s.jerk_time_s = tj;
  s.accel_time_s = ta;
  return s;
}

/// Duration of the time-optimal rest-to-rest move (the closed forms above).
[[nodiscard]] inline double move_duration_s(double distance_rad, double v, double a, double j = 0.0) noexcept {
  return shape_of(distance_rad, v, a, j).duration_s();
}

inline constexpr std::size_t kPhasesPerWaypoint = 8;  // seven of the S-curve and the dwell

namespace detail {
struct PhaseWriter {
  std::span<ProfilePhase> out;
  std::size_t count = 0;
  bool full = false;
  void push(const ProfilePhase& p) noexcept {
    if (count < out.size()) out[count++] = p;
    else full = true;
  }
};
}  // namespace detail

/// The limits in force for a waypoint: its overrides, else the defaults.
[[nodiscard]] inline MotionLimits limits_for(const Waypoint& w, const MotionLimits& defaults) noexcept {
  MotionLimits m = defaults;
  if (w.limits.max_velocity_rad_per_s > 0.0) m.max_velocity_rad_per_s = w.limits.max_velocity_rad_per_s;
  if (w.limits.max_acceleration_rad_per_s2 > 0.0) m.max_acceleration_rad_per_s2 = w.limits.max_acceleration_rad_per_s2;
  if (w.limits.max_jerk_rad_per_s3 > 0.0) m.max_jerk_rad_per_s3 = w.limits.max_jerk_rad_per_s3;
  return m;
}

/// Prepares the phases of the moves from start_rad (at rest at t = 0) through
/// the waypoints; writes the timing of each segment to `timing` when it has
/// room (one entry per waypoint). Returns the number of phases written, or 0
/// when `out` is too small (at most kPhasesPerWaypoint × waypoints are needed).
/// Precondition: every limit in force is > 0 for v and a.
inline std::size_t build_profile(double start_rad, std::span<const Waypoint> waypoints, const MotionLimits& defaults,
                                 std::span<ProfilePhase> out, std::span<SegmentTiming> timing = {}) noexcept {
  detail::PhaseWriter w{out};
  double t = 0.0, angle = start_rad;
  for (std::size_t n = 0; n < waypoints.size(); ++n) {
    const Waypoint& wp = waypoints[n];
    const auto segment = std::uint64_t(n + 1);
    const MotionLimits m = limits_for(wp, defaults);
    const double d = wp.angle_rad - angle;
    const double sgn = d >= 0.0 ? 1.0 : -1.0;
    const MoveShape s = shape_of(d, m.max_velocity_rad_per_s, m.max_acceleration_rad_per_s2, m.max_jerk_rad_per_s3);
    const double segment_start = t;
    if (d != 0.0) {
      double p = angle, v = 0.0, acc = 0.0;
      const auto phase = [&](double duration, double jerk, double accel_if_no_jerk) {
        if (!(duration > 0.0)) return;
        if (jerk == 0.0 && s.jerk_time_s == 0.0) acc = accel_if_no_jerk;  // trapezoid: acceleration steps
        w.push({t, p, v, acc, jerk, segment});
        p += duration * (v + duration * (acc / 2.0 + duration * jerk / 6.0));
        v += duration * (acc + duration * jerk / 2.0);
        acc += duration * jerk;
        t += duration;
      };
      const double j = sgn * m.max_jerk_rad_per_s3, a = sgn * m.max_acceleration_rad_per_s2;
      if (s.jerk_time_s > 0.0) {
        phase(s.jerk_time_s, j, 0.0);
        phase(s.accel_time_s, 0.0, 0.0);
        phase(s.jerk_time_s, -j, 0.0);
        acc = 0.0;  // exactly zero at the cruise (rounding of the ramps aside)
        phase(s.cruise_time_s, 0.0, 0.0);
        phase(s.jerk_time_s, -j, 0.0);
        phase(s.accel_time_s, 0.0, 0.0);
        phase(s.jerk_time_s, j, 0.0);
      } else {
        phase(s.accel_time_s, 0.0, a);
        phase(s.cruise_time_s, 0.0, 0.0);
        phase(s.accel_time_s, 0.0, -a);
      }
    }
    const double arrive = t;
    w.push({t, wp.angle_rad, 0.0, 0.0, 0.0, segment});  // dwell: at rest at the target exactly
    t += wp.dwell_s;
    angle = wp.angle_rad;
    if (n < timing.size())
      timing[n] = {segment, segment_start, arrive, n + 1 < waypoints.size() ? t : HUGE_VAL, d == 0.0 ? angle : angle - d,
                   wp.angle_rad};
  }
  return w.full ? 0 : w.count;
}

/// θ_d, ω_d, ω̇_d of a prepared profile at t (θ of the first phase before it).
struct ProfileValue {
  double angle_rad = 0.0, velocity_rad_per_s = 0.0, acceleration_rad_per_s2 = 0.0;
  std::uint64_t segment = 0;
};

[[nodiscard]] DCSERVO_NOINLINE inline ProfileValue evaluate_profile(std::span<const ProfilePhase> phases, double t_s) noexcept {
  if (phases.empty()) return {};
  const auto after = std::upper_bound(phases.begin(), phases.end(), t_s,
                                      [](double t, const ProfilePhase& p) { return t < p.start_s; });
  if (after == phases.begin()) return {phases.front().angle_rad, 0.0, 0.0, 0};
  const ProfilePhase& p = *(after - 1);
  const double tau = t_s - p.start_s;
  return {p.angle_rad + tau * (p.velocity_rad_per_s + tau * (p.acceleration_rad_per_s2 / 2.0 + tau * p.jerk_rad_per_s3 / 6.0)),
          p.velocity_rad_per_s + tau * (p.acceleration_rad_per_s2 + tau * p.jerk_rad_per_s3 / 2.0),
          p.acceleration_rad_per_s2 + tau * p.jerk_rad_per_s3, p.segment};
}

}  // namespace dcservo
