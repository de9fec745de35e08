#include "dcservo/lab/excitation.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "dcservo/any_sensor.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/options/command_options.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/scenario/scenario_limits.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {

FirstOrderTruth first_order_truth(const MotorParameters<double>& p) noexcept {
  return {p.first_order_a_per_s(), p.first_order_b_rad_per_s2_per_v(), p.coulomb_friction_nm / p.inertia_kgm2,
          p.load_torque_nm / p.inertia_kgm2};
}

namespace {

void require(bool ok, const std::string& source, const std::string& option, const std::string& problem) {
  if (!ok) throw ConfigError(source, 0, 0, option, problem);
}

/// Peak-normalised Schroeder multisine on harmonics of 1/duration.
std::vector<double> multisine(const ExcitationOptions& o, std::size_t n, double ts, double amplitude) {
  const double f0 = 1.0 / o.duration_s;
  const int first = std::max(1, int(std::ceil(o.multisine_min_hz / f0)));
  const int last = std::max(first, int(std::floor(o.multisine_max_hz / f0)));
  const int count = last - first + 1;
  std::vector<double> v(n, 0.0);
  for (int m = 0; m < count; ++m) {
    const double phase = -std::numbers::pi * m * (m + 1) / count;
    const double f = (first + m) * f0;
    for (std::size_t k = 0; k < n; ++k) v[k] += std::cos(2.0 * std::numbers::pi * f * double(k) * ts + phase);
  }
  double peak = 0.0;
  for (double x : v) peak = std::max(peak, std::abs(x));
  for (double& x : v) x *= amplitude / peak;
  return v;
}

}  // namespace

void check_excitation(const Scenario& scenario, const ExcitationOptions& o) {
  require_options(o, "excite", Spelling::python);  // the edges check first, in their own spelling
  const double ts = scenario.sample_time_s;
  const double vmax = scenario.motor.voltage_limit_v;
  const double amplitude = o.amplitude_v > 0.0 ? o.amplitude_v : 0.6 * vmax;
  const std::string& src = scenario.source;
  require(amplitude <= vmax, src, "--amplitude-v",
          "= " + general(amplitude) + " V (allowed: ≤ the plant's voltage_limit_v, " + general(vmax) + " V)");
  require(o.duration_s >= double(kMinLogRows) * ts, src, "--duration-s",
          "= " + general(o.duration_s) + " s (allowed: ≥ " + general(kMinLogRows * ts) + " s, at least " +
              std::to_string(kMinLogRows) + " samples)");
  require(o.bit_period_s >= ts, src, "--bit-period-s",
          "= " + general(o.bit_period_s) + " s (allowed: ≥ the sample time " + general(ts) + " s)");
  // The sample bound of `dcservo run` (scenario_limits.hpp, --max-samples): the log is held in memory.
  const double samples = std::floor(o.duration_s / ts + 0.5);
  require(std::isfinite(o.duration_s) && samples <= double(max_samples()), src, "--duration-s",
          "= " + general(o.duration_s) + " s gives " + general(samples) + " samples (allowed: at most " +
              std::to_string(max_samples()) + " samples, --duration-s ≤ " + general(double(max_samples()) * ts) + " s)");
}

MotorLog excite(const Scenario& scenario, const ExcitationOptions& o) {
  check_excitation(scenario, o);
  const double ts = scenario.sample_time_s;
  const double vmax = scenario.motor.voltage_limit_v;
  const double amplitude = o.amplitude_v > 0.0 ? o.amplitude_v : 0.6 * vmax;

  const auto n = std::size_t(o.duration_s / ts + 0.5);
  const LoopSettings<double> settings = scenario.loop_settings();
  DcMotor<double> motor(settings.motor, settings.substeps, settings.integrator);
  configure_plant(motor, settings);
  motor.reset({});
  AnySensor<double> sensor = make_sensor<double>(scenario.sensor);
  sensor.reset();
  std::mt19937_64 bits(o.seed);
  GaussianNoise current_noise(o.seed ^ 0x9e3779b97f4a7c15ULL);
  const std::vector<double> shape =
      o.signal == ExcitationSignal::multisine ? multisine(o, n, ts, amplitude) : std::vector<double>{};
  const auto bit_samples = std::max<std::size_t>(1, std::size_t(o.bit_period_s / ts + 0.5));

  MotorLog log;
  if (scenario.sensor.model == SensorModel::encoder) log.counts_per_rev = scenario.counts_per_output_rev();
  log.sample_time_s = ts;
  log.time_s.reserve(n);
  log.voltage_v.reserve(n);
  log.angle_rad.reserve(n);
  log.current_a.reserve(n);
  std::size_t next_change = 0;
  double level = amplitude;
  double held_terminal_v = 0.0;  // the previous sample's terminal voltage, held over the driver's delay
  for (std::size_t k = 0; k < n; ++k) {
    const double t = double(k) * ts;
    while (next_change < scenario.schedule.size() && scenario.schedule[next_change].at_s <= t + 1e-9 * ts)
      motor.set_parameters(scenario.schedule[next_change++].parameters);
    const MotorState<double> truth = motor.state();
    const Measurement<double> m = sensor.sample(motor.sensed_state(settings.sensor_on_motor_side), ts);
    double v = 0.0;
    if (o.signal == ExcitationSignal::prbs) {
      if (k % bit_samples == 0) level = (bits() >> 63) != 0 ? amplitude : -amplitude;
      v = level;
    } else {
      v = shape[k];
    }
    if (m.angle_rad > o.angle_range_rad && v > 0.0) v = -std::abs(v);
    if (m.angle_rad < -o.angle_range_rad && v < 0.0) v = std::abs(v);
    log.time_s.push_back(t);
    log.voltage_v.push_back(v);
    log.angle_rad.push_back(m.angle_rad);
    log.current_a.push_back(truth.current_a + o.current_noise_a * current_noise.normal());
    // The log holds the command, as a lab records it; the driver (if any) puts its terminal voltage on the
    // motor, after its delay as in the closed loop (driver.hpp).
    const double terminal = settings.has_driver ? driver_terminal_voltage(v, settings.driver) : v;
    step_through_delay(motor, held_terminal_v, terminal, ts, settings.has_driver ? settings.driver.delay_s : 0.0);
    held_terminal_v = terminal;
  }
  return log;
}

}  // namespace dcservo::io
