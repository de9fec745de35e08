// examples/embedded/servo_run.hpp — paper case 1-1 (ramp 90°/s, no
// attachment, ideal sensor, Ts = 1 ms, 10 s) with the adaptive-ρ sliding mode
// controller and its RLS estimator against the DcMotor plant model, in
// Scalar (float on the Cortex-M4F). Shared by the firmware (firmware.cpp)
// and the host build (host.cpp) so both run the same arithmetic.
//
// docs/model.md §4 per sample: sense, estimate (inside the controller),
// reference, v = clamp(v_cmd, ±5 V), hold and integrate.
// Figures (docs/model.md §9), accumulated in Scalar without dcservo/metrics.hpp:
//   rms_error_deg, max_abs_error_deg, energy_paper_j (Eq. 40, nominal R, k_m),
//   energy_electrical_j (∫ v i dt from the plant), final Â, B̂.
// Includes only allocation-free headers without Eigen (<variant> comes with
// estimator.hpp's run-time one-of, which this loop does not instantiate).
#pragma once

#include <cmath>

#include "dcservo/control_step.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"

namespace servo_example {

template <typename Scalar>
struct RunFigures {
  Scalar rms_error_deg = 0, max_abs_error_deg = 0, energy_paper_j = 0, energy_electrical_j = 0;
  Scalar final_a_hat = 0, final_b_hat = 0;
};

template <typename Scalar>
RunFigures<Scalar> run_case_1_1(dcservo::Integrator integrator, int samples = 10000) noexcept {
  using namespace dcservo;
  const Scalar ts = Scalar(1e-3);
  DcMotor<Scalar> motor(qube_servo_2<Scalar>(Attachment::none), 10, integrator);
  motor.prepare(double(ts));
  IdealSensor<Scalar> sensor;
  const Reference<Scalar> reference = paper_ramp<Scalar>();
  SlidingModeParameters<Scalar> p;  // docs/model.md defaults: c = 20, r = 0.5, α = 20, ρ_min = 20
  p.mode = SwitchingGainMode::adaptive;
  PaperSlidingModeController<Scalar> controller(p);  // the paper RLS fixed: no robust code in the image
  const Scalar km = Scalar(QubeServo2::backemf_constant_v_s_per_rad), r = Scalar(QubeServo2::resistance_ohm);
  const Scalar deg = Scalar(57.29577951308232);
  Scalar previous_v = 0, sum_sq = 0, max_abs = 0, energy_paper = 0;
  for (int k = 0; k < samples; ++k) {
    const Measurement<Scalar> m = sensor.sample(motor.state(), ts);
    const ControlStep<Scalar> control = control_step(controller, reference, m, Scalar(k) * ts, previous_v, ts, Scalar(5));
    const ReferenceSample<Scalar>& ref = control.reference;
    const Scalar v = control.applied.voltage_v;
    const Scalar e = ref.angle_rad - motor.state().angle_rad;
    sum_sq += e * e;
    max_abs = std::abs(e) > max_abs ? std::abs(e) : max_abs;
    energy_paper += v * (v - km * m.velocity_rad_per_s) / r * ts;
    motor.step(v, ts);
    previous_v = v;
  }
  RunFigures<Scalar> f;
  f.rms_error_deg = std::sqrt(sum_sq / Scalar(samples)) * deg;
  f.max_abs_error_deg = max_abs * deg;
  f.energy_paper_j = energy_paper;
  f.energy_electrical_j = motor.energy().electrical_j;
  f.final_a_hat = controller.estimator().estimate().a_hat_per_s;
  f.final_b_hat = controller.estimator().estimate().b_hat;
  return f;
}

/// Minimal text formatting (no printf: newlib's pulls in malloc).
struct Text {
  char buffer[512];
  int length = 0;
  void put(char c) noexcept {
    if (length < int(sizeof buffer) - 1) buffer[length++] = c;
    buffer[length] = '\0';
  }
  void put(const char* s) noexcept {
    while (*s) put(*s++);
  }
  void put_hex(unsigned value) noexcept {
    put("0x");
    for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(value >> shift) & 0xFu]);
  }
  /// x in scientific notation with 8 significant digits, e.g. 3.7837208e-01.
  void put_scientific(float x) noexcept {
    if (x != x) return put("nan");
    if (x < 0) { put('-'); x = -x; }
    if (x > 3.4e38f) return put("inf");
    double v = x;
    int exponent = 0;
    if (v != 0.0) {
      while (v >= 10.0) { v /= 10.0; ++exponent; }
      while (v < 1.0) { v *= 10.0; --exponent; }
    }
    long digits = long(v * 1e7 + 0.5);  // 8 significant digits
    if (digits >= 100000000L) { digits /= 10; ++exponent; }
    char d[8];
    for (int n = 7; n >= 0; --n) { d[n] = char('0' + digits % 10); digits /= 10; }
    put(d[0]);
    put('.');
    for (int n = 1; n < 8; ++n) put(d[n]);
    put('e');
    put(exponent < 0 ? '-' : '+');
    const int e = exponent < 0 ? -exponent : exponent;
    put(char('0' + e / 10));
    put(char('0' + e % 10));
  }
  void put_field(const char* name, float value) noexcept {
    unsigned bits;
    __builtin_memcpy(&bits, &value, sizeof bits);
    put(' ');
    put(name);
    put('=');
    put_scientific(value);
    put('/');
    put_hex(bits);
  }
};

/// One line: "case-1-1 smc-adaptive <integrator> name=value/bits ...\n".
inline void format_figures(Text& t, const char* integrator, const RunFigures<float>& f) noexcept {
  t.length = 0;
  t.put("case-1-1 smc-adaptive ");
  t.put(integrator);
  t.put_field("rms_error_deg", f.rms_error_deg);
  t.put_field("max_abs_error_deg", f.max_abs_error_deg);
  t.put_field("energy_paper_j", f.energy_paper_j);
  t.put_field("energy_electrical_j", f.energy_electrical_j);
  t.put_field("a_hat", f.final_a_hat);
  t.put_field("b_hat", f.final_b_hat);
  t.put('\n');
}

}  // namespace servo_example
