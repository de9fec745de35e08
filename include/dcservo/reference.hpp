// dcservo/reference.hpp — desired trajectories with analytic derivatives (docs/model.md §3).
//
// A reference is a sum of up to kMaxComponents components, each inactive
// before its start time t₀ (τ = t − t₀ ≥ 0):
//   ramp:  θ_d = slope·τ,                      ω_d = slope,           ω̇_d = 0
//   sine:  θ_d = a·sin(2π f τ + φ),            ω_d = a 2πf cos(·),    ω̇_d = −a (2πf)² sin(·)
//   step:  θ_d = h·s(τ/T_r), s(x) = 10x³ − 15x⁴ + 6x⁵ on [0, 1] (minimum-jerk
//          smoothing over rise time T_r; T_r = 0 gives the ideal step with
//          ω_d = ω̇_d = 0), s = 1 for x ≥ 1.
//   move:  a prepared profile through waypoints (motion_profile.hpp), held
//          by the caller and seen through a span
//   table: a prepared recorded reference (reference_table.hpp), likewise
// plus a constant offset. Output: θ_d [rad], ω_d [rad/s], ω̇_d [rad/s²] at t
// and the segment index (the move in progress: a step component counts 1 from
// its start, a move profile its segment n = 1, 2, …; 0 for ramps, sines, tables),
// so that a controller sees a new move start (self_tuning.hpp, reaching = "aware").
// Preconditions: finite parameters, frequency ≥ 0, rise time ≥ 0; the
// profile and table outlive the Reference (the loader keeps them).
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <span>

#include <algorithm>
#include <cstdint>

#include "dcservo/inline.hpp"
#include "dcservo/motion_profile.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/reference_table.hpp"

namespace dcservo {

template <typename Scalar>
struct ReferenceSample {
  Scalar angle_rad = Scalar(0);
  Scalar velocity_rad_per_s = Scalar(0);
  Scalar acceleration_rad_per_s2 = Scalar(0);
  // 64 bits, not 32: a ReferenceSample<double> of 32 bytes is copied as two
  // aligned 16-byte halves; at 28 bytes GCC copied it with overlapping moves,
  // and the controller's load of (θ_d, ω_d) waited on a failed store
  // forwarding every sample (docs/performance.md, "Where the time goes").
  std::uint64_t segment = 0;
  friend bool operator==(const ReferenceSample&, const ReferenceSample&) = default;
};

enum class ReferenceKind { ramp, sine, step, move, table };
constexpr std::array<EnumText<ReferenceKind>, 5> enum_table(EnumTag<ReferenceKind>) noexcept {
  return {{{"ramp", ReferenceKind::ramp},
           {"sine", ReferenceKind::sine},
           {"step", ReferenceKind::step},
           {"move", ReferenceKind::move},
           {"table", ReferenceKind::table}}};
}

template <typename Scalar>
struct ReferenceComponent {
  ReferenceKind type = ReferenceKind::ramp;
  Scalar start_s = Scalar(0);
  Scalar slope_rad_per_s = Scalar(1.5707963267948966);  // ramp
  Scalar amplitude_rad = Scalar(1.5707963267948966);    // sine
  Scalar frequency_hz = Scalar(0.5);                    // sine
  Scalar phase_rad = Scalar(0);                         // sine
  Scalar height_rad = Scalar(1);                        // step
  Scalar rise_time_s = Scalar(0);                       // step
  friend bool operator==(const ReferenceComponent&, const ReferenceComponent&) = default;

  [[nodiscard]] ReferenceSample<Scalar> evaluate(Scalar t_s) const noexcept {
    const Scalar tau = t_s - start_s;
    if (!(tau >= Scalar(0))) return {};
    switch (type) {
      case ReferenceKind::ramp:
        return {slope_rad_per_s * tau, slope_rad_per_s, Scalar(0)};
      case ReferenceKind::sine: {
        const Scalar w = Scalar(6.283185307179586) * frequency_hz;
        const Scalar arg = w * tau + phase_rad;
        const Scalar s = std::sin(arg), c = std::cos(arg);
        return {amplitude_rad * s, amplitude_rad * w * c, -amplitude_rad * w * w * s};
      }
      case ReferenceKind::step: {
        if (rise_time_s <= Scalar(0) || tau >= rise_time_s) return {height_rad, Scalar(0), Scalar(0), 1};
        const Scalar x = tau / rise_time_s;
        const Scalar x2 = x * x, x3 = x2 * x;
        const Scalar s = x3 * (Scalar(10) - Scalar(15) * x + Scalar(6) * x2);
        const Scalar ds = Scalar(30) * x2 * (Scalar(1) - Scalar(2) * x + x2);
        const Scalar dds = Scalar(60) * x * (Scalar(1) - Scalar(3) * x + Scalar(2) * x2);
        return {height_rad * s, height_rad * ds / rise_time_s, height_rad * dds / (rise_time_s * rise_time_s), 1};
      }
      case ReferenceKind::move:   // the prepared profile (Reference::set_profile)
      case ReferenceKind::table:  // the prepared table (Reference::set_table)
        return {};
    }
    return {};
  }
};

/// The keys of [reference] and [[reference.add]]; each applies to its shapes.
template <typename Scalar>
constexpr auto fields(FieldsOf<ReferenceComponent<Scalar>>) noexcept {
  using P = ReferenceComponent<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("type", &P::type, "", r::real, "Shape (docs/model.md §3)."),
      field("start_s", &P::start_s, "s", r::nonnegative, "Time the component starts."),
      field("slope_rad_per_s", &P::slope_rad_per_s, "rad/s", r::real, "Ramp slope.", "ramp"),
      field("amplitude_rad", &P::amplitude_rad, "rad", r::real, "Sine amplitude.", "sine"),
      field("frequency_hz", &P::frequency_hz, "Hz", r::nonnegative, "Sine frequency.", "sine"),
      field("phase_rad", &P::phase_rad, "rad", r::real, "Sine phase.", "sine"),
      field("amplitude_rad", &P::height_rad, "rad", r::real, "Step height.", "step"),
      field("rise_time_s", &P::rise_time_s, "s", r::nonnegative,
            "Step smoothing time (minimum-jerk); 0 for an ideal step.", "step"),
  };
}
static_assert(lists_every_member<ReferenceComponent<double>>());

template <typename Scalar>
class Reference {
 public:
  static constexpr int kMaxComponents = 8;

  Reference() = default;
  explicit Reference(const ReferenceComponent<Scalar>& c, Scalar offset_rad = Scalar(0)) noexcept
      : offset_rad_(offset_rad) {
    add(c);
  }
  /// Adds a component; returns false (and changes nothing) when full.
  bool add(const ReferenceComponent<Scalar>& c) noexcept {
    assert(check(c).ok());
    if (count_ >= kMaxComponents) return false;
    components_[count_++] = c;
    return true;
  }
  void set_offset_rad(Scalar offset_rad) noexcept { offset_rad_ = offset_rad; }
  [[nodiscard]] Scalar offset_rad() const noexcept { return offset_rad_; }

  /// The prepared move profile (motion_profile.hpp) added to the components; empty: none.
  void set_profile(std::span<const ProfilePhase> phases) noexcept { profile_ = phases; }
  /// The prepared recorded reference (reference_table.hpp) added to the components; empty: none.
  void set_table(std::span<const TablePoint> rows) noexcept { table_ = rows; }
  [[nodiscard]] std::span<const ProfilePhase> profile() const noexcept { return profile_; }
  [[nodiscard]] std::span<const TablePoint> table() const noexcept { return table_; }

  [[nodiscard]] DCSERVO_ALWAYS_INLINE ReferenceSample<Scalar> evaluate(Scalar t_s) const noexcept {
    ReferenceSample<Scalar> r{offset_rad_, Scalar(0), Scalar(0)};
    for (int n = 0; n < count_; ++n) {
      const auto c = components_[n].evaluate(t_s);
      r.angle_rad += c.angle_rad;
      r.velocity_rad_per_s += c.velocity_rad_per_s;
      r.acceleration_rad_per_s2 += c.acceleration_rad_per_s2;
      r.segment += c.segment;
    }
    if (!profile_.empty()) {
      const ProfileValue p = evaluate_profile(profile_, double(t_s));
      r.angle_rad += Scalar(p.angle_rad);
      r.velocity_rad_per_s += Scalar(p.velocity_rad_per_s);
      r.acceleration_rad_per_s2 += Scalar(p.acceleration_rad_per_s2);
      r.segment += p.segment;
    }
    if (!table_.empty()) {
      const TableValue p = evaluate_table(table_, double(t_s));
      r.angle_rad += Scalar(p.angle_rad);
      r.velocity_rad_per_s += Scalar(p.velocity_rad_per_s);
      r.acceleration_rad_per_s2 += Scalar(p.acceleration_rad_per_s2);
    }
    return r;
  }
  [[nodiscard]] int size() const noexcept { return count_; }
  [[nodiscard]] const ReferenceComponent<Scalar>& component(int n) const noexcept { return components_[n]; }
  /// Member-wise (the unused components are default-constructed on both
  /// sides), the profile and table by their contents.
  friend bool operator==(const Reference& x, const Reference& y) noexcept {
    return x.components_ == y.components_ && x.count_ == y.count_ && x.offset_rad_ == y.offset_rad_ &&
           std::equal(x.profile_.begin(), x.profile_.end(), y.profile_.begin(), y.profile_.end()) &&
           std::equal(x.table_.begin(), x.table_.end(), y.table_.begin(), y.table_.end());
  }

 private:
  std::array<ReferenceComponent<Scalar>, kMaxComponents> components_{};
  int count_ = 0;
  Scalar offset_rad_ = Scalar(0);
  std::span<const ProfilePhase> profile_{};
  std::span<const TablePoint> table_{};
};

/// θ_d, ω_d, ω̇_d at t_k = k·Ts for k = 0 … out.size() − 1, evaluated exactly
/// as the loop does (at Scalar(k·Ts)), so that runs sharing one reference
/// (the controllers of a scenario) evaluate it once. No allocation: the
/// caller owns `out`.
template <typename Scalar>
void tabulate(const Reference<Scalar>& reference, double sample_time_s,
              std::span<ReferenceSample<Scalar>> out) noexcept {
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = reference.evaluate(Scalar(double(k) * sample_time_s));
}

/// docs/model.md §3 defaults for the paper cases.
template <typename Scalar>
Reference<Scalar> paper_ramp() noexcept {
  ReferenceComponent<Scalar> c;
  c.type = ReferenceKind::ramp;
  return Reference<Scalar>(c);
}
template <typename Scalar>
Reference<Scalar> paper_sine() noexcept {
  ReferenceComponent<Scalar> c;
  c.type = ReferenceKind::sine;
  return Reference<Scalar>(c);
}

}  // namespace dcservo
