// fuzz/fuzz_targets.hpp — the bodies of the libFuzzer harnesses, shared with
// tests/scenario/fuzz_regressions_test.cpp which replays fuzz/regressions/.
//
// loader:     bytes → load_scenario_string; anything but ConfigError is a bug.
// controller: bytes → measurement, reference, previous voltage, Ts and
//             estimator settings → every controller's step (PID, LQR, SMC fixed
//             and adaptive with the paper and robust estimators), a few steps
//             each; the voltage after limit_voltage must be finite and within
//             ±V_max, and an SMC's own command must be finite for plausible
//             measurements (|θ_m|, |ω_m| ≤ 1e6).
// Both return normally or abort (std::abort) on a violated property.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "dcservo/controller.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace dcservo::fuzz {

inline void fuzz_loader(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const io::Scenario s = io::load_scenario_string(text, "fuzz.toml", io::ExtendsPolicy::refuse);  // no file access
    io::validate(s);  // a loaded scenario is valid
  } catch (const io::ConfigError&) {
  }
}

/// Reads doubles from the bytes (0 when exhausted); raw bit patterns included.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  double raw() {
    double x = 0;
    if (pos_ + sizeof x <= size_) std::memcpy(&x, data_ + pos_, sizeof x);
    pos_ += sizeof x;
    return x;
  }
  /// A finite value in [lo, hi] from 4 bytes.
  double in(double lo, double hi) {
    std::uint32_t u = 0;
    if (pos_ + 4 <= size_) std::memcpy(&u, data_ + pos_, 4);
    pos_ += 4;
    return lo + (hi - lo) * (double(u) / 4294967295.0);
  }
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : std::uint8_t(0); }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

template <typename Scalar>
void check_controller(AnyController<Scalar> c, ByteReader& in, bool raw_values, bool smc) {
  const Scalar limit = Scalar(in.in(0.1, 24.0));
  Scalar previous = 0;
  for (int k = 0; k < 8; ++k) {
    ControlInput<Scalar> ci;
    auto pick = [&](double lo, double hi) { return raw_values && (in.byte() & 1) ? Scalar(in.raw()) : Scalar(in.in(lo, hi)); };
    ci.measurement.angle_rad = pick(-1e4, 1e4);
    ci.measurement.velocity_rad_per_s = pick(-1e3, 1e3);
    ci.reference.angle_rad = Scalar(in.in(-1e4, 1e4));
    ci.reference.velocity_rad_per_s = Scalar(in.in(-1e3, 1e3));
    ci.reference.acceleration_rad_per_s2 = Scalar(in.in(-1e5, 1e5));
    ci.previous_voltage_v = previous;
    ci.sample_time_s = Scalar(in.in(1e-5, 1e-1));
    const Scalar command = c.update(ci);
    const auto v = limit_voltage(command, limit);
    if (!std::isfinite(v.voltage_v) || std::abs(v.voltage_v) > limit) {
      std::fprintf(stderr, "voltage %g outside ±%g\n", double(v.voltage_v), double(limit));
      std::abort();
    }
    // Plausible inputs (|θ_m|, |ω_m| ≤ 1e6): the SMC's own command is finite. Beyond
    // that (e.g. ω_m = 1e308, found by this fuzzer: c·e₂ overflows) only the
    // limiter's guarantee holds, which is checked above for every input.
    // Likewise the literal paper RLS has no projection of Â: on absurd data (Ts = 1e-5 s,
    // |ω̇_d| = 1e5 in float) Â ω_m can overflow ρ (also found by this fuzzer).
    bool plausible = std::abs(ci.measurement.angle_rad) <= Scalar(1e6) &&
                     std::abs(ci.measurement.velocity_rad_per_s) <= Scalar(1e6);
    if (const auto* s = c.sliding_mode()) {
      const auto e = s->estimator().estimate();
      plausible = plausible && std::abs(e.a_hat_per_s) <= Scalar(1e12) && std::abs(s->estimator().load_estimate()) <= Scalar(1e12);
    }
    if (smc && plausible && !std::isfinite(command)) {
      std::fprintf(stderr, "SMC command %g non-finite: theta %g omega %g ref %g %g %g ts %g v %g\n", double(command),
                   double(ci.measurement.angle_rad), double(ci.measurement.velocity_rad_per_s), double(ci.reference.angle_rad),
                   double(ci.reference.velocity_rad_per_s), double(ci.reference.acceleration_rad_per_s2),
                   double(ci.sample_time_s), double(ci.previous_voltage_v));
      std::abort();
    }
    previous = v.voltage_v;
  }
}

template <typename Scalar>
void fuzz_controller_scalar(ByteReader& in, bool raw_values) {
  PidParameters<Scalar> pid;
  pid.anti_windup = in.byte() & 1;
  check_controller<Scalar>(PidController<Scalar>(pid), in, raw_values, false);
  LqrParameters<Scalar> lqr;
  lqr.gain = {Scalar(-31.62), Scalar(-0.988)};
  lqr.nominal_a_per_s = Scalar(45.1);
  lqr.nominal_b = Scalar(1074.6);
  check_controller<Scalar>(LqrController<Scalar>(lqr), in, raw_values, false);
  for (int mode = 0; mode < 2; ++mode)
    for (int method = 0; method < 2; ++method) {
      SlidingModeParameters<Scalar> p;
      p.mode = mode ? SwitchingGainMode::adaptive : SwitchingGainMode::fixed;
      p.c = Scalar(in.in(0.1, 200));
      p.rho = Scalar(in.in(0, 2000));
      p.estimator.method = method ? EstimatorMethod::robust : EstimatorMethod::paper;
      p.estimator.rls.initial_estimate = {Scalar(in.in(-1e3, 1e3)), Scalar(in.in(-1e4, 1e4))};
      p.estimator.rls.initial_covariance = {Scalar(in.in(1e-6, 1e4)), Scalar(in.in(1e-6, 1e8))};
      p.estimator.rls.covariance_max = {Scalar(1e4), Scalar(1e8)};
      p.estimator.robust.initial_estimate = {Scalar(in.in(0, 1e3)), Scalar(in.in(1, 1e4)), Scalar(in.in(-1e3, 1e3))};
      p.estimator.robust.prior_covariance = {Scalar(in.in(1e-3, 1e4)), Scalar(in.in(1e-3, 1e6)), Scalar(in.in(1e-3, 1e6))};
      check_controller<Scalar>(SlidingModeController<Scalar>(p), in, raw_values, true);
    }
}

inline void fuzz_controller(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::uint8_t mode = in.byte();
  if (mode & 2) fuzz_controller_scalar<float>(in, mode & 1);
  else fuzz_controller_scalar<double>(in, mode & 1);
}

}  // namespace dcservo::fuzz
