// 02_your_own_loop — the adaptive sliding mode controller (RLS + self-tuning
// rho) in a hardware-style loop: every period read the angle, step the
// controller, write the voltage. A simulated QUBE-Servo 2 with its encoder
// stands in for the motor; replace `Hardware` with your driver.
//
// Uses only the header-only numeric core (no files, no heap in the loop).
#include <cmath>
#include <cstdio>

#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace {

constexpr double kTs = 1e-3;        // controller period [s]
constexpr double kVoltageLimit = 5.0;

/// Stand-in for the real motor: an encoder to read, an amplifier to write.
class Hardware {
 public:
  Hardware() : plant_(dcservo::qube_servo_2<double>(dcservo::Attachment::disk), 10) {}
  /// What your encoder driver returns: the angle (and the filtered velocity).
  dcservo::Measurement<double> read_sensor() { return encoder_.sample(plant_.state(), kTs); }
  /// What your amplifier does: hold v for one period (here: integrate the plant).
  void write_voltage(double v) { plant_.step(v, kTs); }
  [[nodiscard]] double true_angle() const { return plant_.state().angle_rad; }

 private:
  dcservo::DcMotor<double> plant_;
  dcservo::EncoderSensor<double> encoder_{};
};

}  // namespace

int main() {
  Hardware hw;
  dcservo::SlidingModeParameters<double> p;  // docs/model.md defaults: c = 20, r = 0.5, alpha = 20, rho_min = 20
  p.mode = dcservo::SwitchingGainMode::adaptive;
  dcservo::SlidingModeController<double> controller(p);
  const dcservo::Reference<double> reference = dcservo::paper_sine<double>();

  double previous_voltage = 0.0, sum_sq_error = 0.0;
  const int samples = 5000;
  std::printf("%6s %10s %10s %8s %8s %8s %8s\n", "t [s]", "theta_d", "theta", "v [V]", "A^", "B^", "rho");
  for (int k = 0; k < samples; ++k) {
    const double t = k * kTs;
    const dcservo::Measurement<double> m = hw.read_sensor();                   // 1. read
    const dcservo::ReferenceSample<double> r = reference.evaluate(t);
    const double command = controller.update({m, r, previous_voltage, kTs});   // 2. step the controller
    const double v = dcservo::limit_voltage(command, kVoltageLimit).voltage_v;  //    clamp to +-5 V
    hw.write_voltage(v);                                                        // 3. write
    previous_voltage = v;

    const double error = r.angle_rad - m.angle_rad;
    sum_sq_error += error * error;
    if (k % 500 == 0) {
      const auto& s = controller.signals();
      std::printf("%6.2f %10.4f %10.4f %8.3f %8.2f %8.1f %8.1f\n", t, r.angle_rad, m.angle_rad, v,
                  s.a_hat_per_s, s.b_hat, s.rho);
    }
  }
  const double rms_deg = std::sqrt(sum_sq_error / samples) * 57.29577951308232;
  std::printf("\nRMS error (measured angle) %.3f deg\n", rms_deg);
  return rms_deg < 5.0 ? 0 : 1;  // the paper's bound for the sine cases
}
