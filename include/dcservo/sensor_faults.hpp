// dcservo/sensor_faults.hpp — faults injected between the sensor and the
// controller (closed_loop.hpp), and the guard that keeps them from reaching a
// control law as non-finite numbers.
//
// A SensorFault is active on samples first_sample ≤ k < first_sample + sample_count:
//   nan / inf / neg_inf: the chosen signal(s) read NaN, +∞ or −∞
//   stuck:               both signals repeat the last value read before the fault
//   glitch:              θ_m + angle_offset_rad (an encoder count jump), ω_m unchanged
// Sample-time jitter: the true sampling instant is t_k + δ_k, δ_k uniform in
// [−jitter_s, jitter_s] (seeded, δ_0 = 0); the plant is integrated over
// the true period Ts + δ_{k+1} − δ_k while the controller assumes Ts.
// MeasurementGuard: a non-finite θ_m or ω_m is replaced by the last finite
// value of that signal (0 before any), so every controller sees finite data
// (a held sample, which the estimators recognise and skip).
// Output flags: kFaultNonFiniteMeasurement, kFaultStuckMeasurement,
// kFaultGlitchMeasurement (sample_record.hpp). noexcept, allocation-free; the
// fault list is a caller-owned span. Preconditions: jitter_s < Ts/2.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "dcservo/all_finite.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/measurement.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {

enum class SensorFaultKind { nan, inf, neg_inf, stuck, glitch };
constexpr std::array<EnumText<SensorFaultKind>, 5> enum_table(EnumTag<SensorFaultKind>) noexcept {
  return {{{"nan", SensorFaultKind::nan},
           {"inf", SensorFaultKind::inf},
           {"-inf", SensorFaultKind::neg_inf},
           {"stuck", SensorFaultKind::stuck},
           {"glitch", SensorFaultKind::glitch}}};
}
enum class FaultSignal { both, angle, velocity };
constexpr std::array<EnumText<FaultSignal>, 3> enum_table(EnumTag<FaultSignal>) noexcept {
  return {{{"both", FaultSignal::both}, {"angle", FaultSignal::angle}, {"velocity", FaultSignal::velocity}}};
}

struct SensorFault {
  std::uint64_t first_sample = 0;
  std::uint64_t sample_count = 1;
  SensorFaultKind kind = SensorFaultKind::nan;
  FaultSignal signal = FaultSignal::both;
  double angle_offset_rad = 0.0;  // glitch
  [[nodiscard]] bool active(std::uint64_t k) const noexcept {
    return k >= first_sample && k - first_sample < sample_count;
  }
};

template <typename Scalar>
struct InjectedMeasurement {
  Measurement<Scalar> measurement{};
  std::uint32_t faults = kFaultNone;
};

template <typename Scalar>
class SensorFaultInjector {
 public:
  SensorFaultInjector() = default;
  explicit SensorFaultInjector(std::span<const SensorFault> faults) noexcept : faults_(faults) {}

  void reset() noexcept { last_ = {}; }
  [[nodiscard]] bool has_faults() const noexcept { return !faults_.empty(); }

  [[nodiscard]] DCSERVO_ALWAYS_INLINE InjectedMeasurement<Scalar> apply(std::uint64_t k,
                                                                       const Measurement<Scalar>& m) noexcept {
    if (faults_.empty()) [[likely]] return {m, non_finite_flag(m)};  // `last_` is only read by a stuck fault
    return inject(k, m);
  }

 private:
  static std::uint32_t non_finite_flag(const Measurement<Scalar>& m) noexcept {
    return all_finite(m.angle_rad, m.velocity_rad_per_s) ? kFaultNone : kFaultNonFiniteMeasurement;
  }
  DCSERVO_NOINLINE InjectedMeasurement<Scalar> inject(std::uint64_t k, const Measurement<Scalar>& m) noexcept {
    InjectedMeasurement<Scalar> out{m, kFaultNone};
    bool stuck = false;
    for (const SensorFault& f : faults_) {
      if (!f.active(k)) continue;
      auto set = [&](Scalar value) {
        if (f.signal != FaultSignal::velocity) out.measurement.angle_rad = value;
        if (f.signal != FaultSignal::angle) out.measurement.velocity_rad_per_s = value;
      };
      switch (f.kind) {
        case SensorFaultKind::nan: set(std::numeric_limits<Scalar>::quiet_NaN()); break;
        case SensorFaultKind::inf: set(std::numeric_limits<Scalar>::infinity()); break;
        case SensorFaultKind::neg_inf: set(-std::numeric_limits<Scalar>::infinity()); break;
        case SensorFaultKind::stuck: stuck = true; break;
        case SensorFaultKind::glitch:
          out.measurement.angle_rad += Scalar(f.angle_offset_rad);
          out.faults |= kFaultGlitchMeasurement;
          break;
      }
    }
    if (stuck) {
      out.measurement = last_;
      out.faults |= kFaultStuckMeasurement;
    } else {
      last_ = out.measurement;
    }
    out.faults |= non_finite_flag(out.measurement);
    return out;
  }

  std::span<const SensorFault> faults_{};
  Measurement<Scalar> last_{};
};

/// Replaces non-finite measurement values by the last finite ones.
template <typename Scalar>
class MeasurementGuard {
 public:
  void reset() noexcept { last_ = {}; }
  [[nodiscard]] DCSERVO_ALWAYS_INLINE Measurement<Scalar> apply(const Measurement<Scalar>& m) noexcept {
    if (all_finite(m.angle_rad, m.velocity_rad_per_s)) [[likely]] {
      last_ = m;
      return m;
    }
    Measurement<Scalar> out = m;
    if (std::isfinite(m.angle_rad)) last_.angle_rad = m.angle_rad; else out.angle_rad = last_.angle_rad;
    if (std::isfinite(m.velocity_rad_per_s)) last_.velocity_rad_per_s = m.velocity_rad_per_s;
    else out.velocity_rad_per_s = last_.velocity_rad_per_s;
    return out;
  }

 private:
  Measurement<Scalar> last_{};
};

/// δ_k of the sampling instants (uniform, seeded; δ_0 = 0).
class SampleJitter {
 public:
  SampleJitter() = default;
  SampleJitter(double max_s, std::uint64_t seed) noexcept : max_s_(max_s), seed_(seed), noise_(seed) {}
  void reset() noexcept { noise_.reset(seed_); }
  [[nodiscard]] double next() noexcept {
    if (!(max_s_ > 0.0)) return 0.0;
    return max_s_ * (2.0 * noise_.uniform() - 1.0);
  }
  [[nodiscard]] double max_s() const noexcept { return max_s_; }

 private:
  double max_s_ = 0.0;
  std::uint64_t seed_ = 1;
  GaussianNoise noise_{1};
};

}  // namespace dcservo
