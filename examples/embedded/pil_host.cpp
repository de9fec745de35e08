// The processor-in-the-loop run of pil.cpp on the host, without QEMU or a
// virtual motor: the same HardwareLoop<float, …> and controllers, against the
// plant the virtual motor serves in lockstep (DcMotor, exact ZOH over Ts,
// counts floor(θ/Δ), 2048 counts/rev) with the voltage rounded to whole
// millivolts as the serial line carries it, then through the scenario's
// [driver] as the virtual motor serves it (driver.hpp: PWM steps, then the
// delay; boards.sh passes the resolved keys of scenarios/boards/*.toml).
// scripts/test.d/boards.sh checks that the firmware's figures equal these
// (the same float arithmetic).
//   servo_pil_host pid|smc SUPPLY_V PWM_BITS DELAY_S
//     → "pil-host <controller> rms_error_deg=…"
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/hardware_loop.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"

namespace {

constexpr double kTs = 2e-3;
constexpr int kSamples = 1500;

struct LockstepPlant final : dcservo::HardwareInterface<float> {
  dcservo::DriverParameters<double> bridge;  // the scenario's [driver]
  dcservo::DcMotor<double> motor{dcservo::qube_servo_2<double>(dcservo::Attachment::none), 10,
                                 dcservo::Integrator::exact_zoh};
  dcservo::EncoderReading read_encoder(std::int64_t) noexcept override {
    dcservo::EncoderReading r;
    r.counts = std::int64_t(std::floor(motor.state().angle_rad / (6.283185307179586 / 2048)));
    r.status = dcservo::HardwareStatus::ok;
    return r;
  }
  double held_v = 0.0;  // the previous terminal voltage, held over the delay
  dcservo::HardwareStatus write_voltage(float v) noexcept override {
    const double terminal = dcservo::driver_terminal_voltage(double(std::lround(v * 1000.0f)) * 1e-3, bridge);
    dcservo::step_through_delay(motor, held_v, terminal, kTs, bridge.delay_s);
    held_v = terminal;
    return dcservo::HardwareStatus::ok;
  }
};

template <typename Controller>
void run(const char* name, const Controller& controller, const dcservo::DriverParameters<double>& bridge) {
  LockstepPlant plant;
  plant.bridge = bridge;
  plant.motor.prepare(kTs);
  dcservo::HardwareLoopSettings<float> s;
  s.sample_time_s = kTs;
  s.counts_per_rev = 2048;
  s.velocity_cutoff_rad_per_s = 50.0f;
  s.voltage_limit_v = 5.0f;
  dcservo::HardwareLoop<float, Controller> loop(s, dcservo::paper_sine<float>(), controller);
  float sum_sq = 0, max_abs = 0;
  for (int k = 0; k < kSamples; ++k) {
    const dcservo::HardwareSample<float> r = loop.step(plant, 0);
    const float e = r.reference.angle_rad - r.measured.angle_rad;
    sum_sq += e * e;
    max_abs = std::abs(e) > max_abs ? std::abs(e) : max_abs;
  }
  std::printf("pil-host %s samples=%d rms_error_deg=%.7e max_abs_error_deg=%.7e\n", name, kSamples,
              double(std::sqrt(sum_sq / float(kSamples)) * 57.29577951308232f), double(max_abs * 57.29577951308232f));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: servo_pil_host pid|smc SUPPLY_V PWM_BITS DELAY_S\n");
    return 2;
  }
  dcservo::DriverParameters<double> bridge;
  bridge.supply_voltage_v = std::strtod(argv[2], nullptr);
  bridge.pwm_bits = int(std::strtol(argv[3], nullptr, 10));
  bridge.delay_s = std::strtod(argv[4], nullptr);
  if (std::strcmp(argv[1], "smc") == 0) {
    dcservo::SlidingModeParameters<float> p;
    p.mode = dcservo::SwitchingGainMode::adaptive;
    p.estimator.method = dcservo::EstimatorMethod::robust;
    run("smc-adaptive-robust", dcservo::SlidingModeController<float, dcservo::RobustMethodEstimator<float>>(p), bridge);
  } else {
    run("pid", dcservo::PidController<float>(), bridge);
  }
  return 0;
}
