// dcservo/closed_loop.hpp — one sample of the loop of docs/model.md §4, and a run.
//
// For k = 0 … N−1, t_k = k·Ts:
//   0. apply plant changes whose at_s ≤ t_k (within 1e-9·Ts; docs/model.md §1)
//   1. sample the sensor: θ_m(k), ω_m(k); inject the scenario's sensor faults,
//      then guard: non-finite values are replaced by the last finite ones
//      (sensor_faults.hpp), so the controller always sees finite data
//   2. (inside the controller, k ≥ 1) update the estimator with ω_m(k−1), v(k−1), ω_m(k)
//   3. evaluate the reference at t_k
//   4. v_cmd(k) from the controller; v(k) = clamp(v_cmd, ±V_max), non-finite → 0 + fault
//      (steps 3–4 are control_step.hpp, shared with the hardware loop)
//   4b. the driver (driver.hpp, when settings.has_driver) turns v(k) into the
//      terminal voltage: PWM resolution, then deadband; the controller and the
//      estimator know only v(k)
//   5. hold the terminal voltage over [t_k, t_{k+1}) and integrate the plant (over
//      Ts + δ_{k+1} − δ_k when sample-time jitter is configured); the driver's
//      current limit acts inside the integration (dc_motor.hpp), and a sample
//      where it held the current records the mean voltage it applied as
//      voltage_terminal_v and counts in current_limited_samples()
// Every sample with an injected fault, jitter, a non-finite or bad-limit
// command, or a drop of V_max carries its flags in SampleRecord::faults.
// Output per sample: a SampleRecord (sample_record.hpp); per run: Figures
// (metrics.hpp). `step` is noexcept and allocation-free; the schedule is a
// caller-owned span, sorted by at_s (precondition); so is the fault list.
// `run` dispatches on the sensor and controller types once, and on whether the
// loop is plain (no schedule, sensor faults, jitter, driver or motor-side
// sensor: those stages compiled out), and then steps the concrete types; `step`
// dispatches every sample. Both give the same records.
// With a reference table (use_reference_table) step 3 reads sample k of it
// instead of evaluating the reference; the records are the same.
// The plant integrates only the electrical energy (EnergyTerms::electrical):
// no figure or record uses the other terms of the energy balance.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>

#include "dcservo/any_sensor.hpp"
#include "dcservo/control_step.hpp"
#include "dcservo/controller.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/metrics.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sample_record.hpp"
#include "dcservo/sensor_faults.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace dcservo {

template <typename Scalar>
struct PlantChange {
  double at_s = 0.0;
  MotorParameters<Scalar> parameters{};
};

template <typename Scalar>
struct LoopSettings {
  double duration_s = 10.0;
  double sample_time_s = 1e-3;
  int substeps = 10;
  /// Plant integration (dc_motor.hpp); exact_zoh falls back to RK4 while τ_c ≠ 0.
  Integrator integrator = Integrator::rk4;
  MotorParameters<Scalar> motor{};
  /// R and k_m used by Eq. 40 (the nominal plant's, docs/model.md §9; output-side k_m).
  double nominal_resistance_ohm = QubeServo2::resistance_ohm;
  double nominal_backemf_v_s_per_rad = QubeServo2::backemf_constant_v_s_per_rad;
  /// The driver stage 4b (off: the terminal voltage is v(k)).
  bool has_driver = false;
  DriverParameters<Scalar> driver{};
  /// A compliant (two-mass) drive (drivetrain.hpp); inactive: rigid.
  Compliance<Scalar> compliance{};
  /// The encoder turns with the rotor (`[sensor] mount = "motor"`): on a drive with two bodies
  /// it reads θ_m/N, not θ_l (DcMotor::motor_side_state).
  bool sensor_on_motor_side = false;
  MotorState<Scalar> initial_state{};
  /// Sample-time jitter: δ_k uniform in [−jitter_s, jitter_s] (< Ts/2).
  double jitter_s = 0.0;
  std::uint64_t jitter_seed = 1;

  [[nodiscard]] std::uint64_t sample_count() const noexcept {
    return std::uint64_t(duration_s / sample_time_s + 0.5);
  }
  /// The driver's current limit the plant integrates with (inf without a driver).
  [[nodiscard]] Scalar current_limit_a() const noexcept {
    return has_driver ? driver.current_limit_a : std::numeric_limits<Scalar>::infinity();
  }
};

/// Gives a plant what of these settings acts inside its integration: the driver's current
/// limit and the drivetrain's compliance (dc_motor.hpp).
template <typename Scalar>
void configure_plant(DcMotor<Scalar>& motor, const LoopSettings<Scalar>& s) noexcept {
  motor.set_current_limit(s.current_limit_a());
  motor.set_compliance(s.compliance);
}

/// The same settings in another scalar type (the motor and driver parameters
/// through their field lists, parameter_fields.hpp; times stay double).
template <typename To, typename From>
[[nodiscard]] LoopSettings<To> convert_loop_settings(const LoopSettings<From>& from) noexcept {
  LoopSettings<To> to;
  to.duration_s = from.duration_s;
  to.sample_time_s = from.sample_time_s;
  to.substeps = from.substeps;
  to.integrator = from.integrator;
  to.motor = convert<MotorParameters<To>>(from.motor);
  to.nominal_resistance_ohm = from.nominal_resistance_ohm;
  to.nominal_backemf_v_s_per_rad = from.nominal_backemf_v_s_per_rad;
  to.has_driver = from.has_driver;
  to.driver = convert<DriverParameters<To>>(from.driver);
  to.compliance = from.compliance.template as<To>();
  to.sensor_on_motor_side = from.sensor_on_motor_side;
  to.initial_state = {To(from.initial_state.angle_rad), To(from.initial_state.velocity_rad_per_s),
                      To(from.initial_state.current_a)};
  to.jitter_s = from.jitter_s;
  to.jitter_seed = from.jitter_seed;
  return to;
}

template <typename Scalar>
class ClosedLoop {
 public:
  ClosedLoop(const LoopSettings<Scalar>& settings, AnySensor<Scalar> sensor, Reference<Scalar> reference,
             AnyController<Scalar> controller, std::span<const PlantChange<Scalar>> schedule = {},
             std::span<const SensorFault> faults = {}) noexcept
      : settings_(settings),
        motor_(settings.motor, settings.substeps, settings.integrator, EnergyTerms::electrical),
        sensor_(sensor),
        reference_(reference),
        controller_(controller),
        schedule_(schedule),
        injector_(faults),
        jitter_(settings.jitter_s, settings.jitter_seed),
        sample_count_(settings.sample_count()),
        metrics_(sample_count_, settings.nominal_resistance_ohm, settings.nominal_backemf_v_s_per_rad) {
    reset();
  }

  void reset() noexcept {
    configure_plant(motor_, settings_);
    motor_.set_parameters(settings_.motor);
    derive_first_order();
    motor_.reset(settings_.initial_state);
    sensor_.reset();
    controller_.reset();
    injector_.reset();
    guard_.reset();
    jitter_.reset();
    offset_s_ = 0.0;
    metrics_ = MetricsAccumulator(sample_count_, settings_.nominal_resistance_ohm,
                                  settings_.nominal_backemf_v_s_per_rad);
    k_ = 0;
    current_limited_samples_ = 0;
    next_change_ = 0;
    previous_voltage_ = Scalar(0);
    previous_terminal_v_ = Scalar(0);
  }

  /// Step 3 reads table[k] from now on; an empty span evaluates again.
  /// Precondition: the table is tabulate(reference, Ts) of this loop's
  /// reference and Ts with at least sample_count() entries, and outlives the
  /// run. A table that is too short, or whose first or last sample differs
  /// from this loop's reference, is not used and the loop evaluates its
  /// reference: returns whether the table is in use.
  bool use_reference_table(std::span<const ReferenceSample<Scalar>> table) noexcept {
    reference_table_ = {};
    if (table.empty() || sample_count_ == 0) return table.empty();
    const bool fits = table.size() >= sample_count_ && table[0] == sample_of_reference(0) &&
                      table[sample_count_ - 1] == sample_of_reference(sample_count_ - 1);
    if (fits) reference_table_ = table;
    return fits;
  }
  [[nodiscard]] std::uint64_t sample_count() const noexcept { return sample_count_; }

  [[nodiscard]] bool done() const noexcept { return k_ >= sample_count_; }
  /// Samples so far in which the driver's current limit held the current (step 5).
  [[nodiscard]] std::uint64_t current_limited_samples() const noexcept { return current_limited_samples_; }
  [[nodiscard]] std::uint64_t sample_index() const noexcept { return k_; }

  /// One sample k (steps 0–5). Precondition: !done().
  SampleRecord<Scalar> step() noexcept {
    return sensor_.visit([&](auto& sensor) noexcept {
      return controller_.visit([&](auto& controller) noexcept { return step_with<false>(sensor, controller); });
    });
  }

  /// Runs the remaining samples, handing each record to `sink`, which returns
  /// void, or bool: false ends the run after that sample.
  template <typename Sink>
  Figures run(Sink&& sink) noexcept(noexcept(sink(std::declval<const SampleRecord<Scalar>&>()))) {
    using Result = decltype(sink(std::declval<const SampleRecord<Scalar>&>()));
    static_assert(std::is_void_v<Result> || std::is_same_v<Result, bool>, "a run sink returns void or bool");
    auto samples = [&](auto plain) {
      sensor_.visit([&](auto& sensor) {
        controller_.visit([&](auto& controller) {
          while (!done()) {
            const SampleRecord<Scalar> r = step_with<decltype(plain)::value>(sensor, controller);
            if constexpr (std::is_same_v<Result, bool>) {
              if (!sink(r)) break;
            } else {
              sink(r);
            }
          }
        });
      });
    };
    if (plain()) samples(std::true_type{});
    else samples(std::false_type{});
    return figures();
  }
  Figures run() noexcept {
    return run([](const SampleRecord<Scalar>&) noexcept {});
  }

  [[nodiscard]] Figures figures() const noexcept { return metrics_.figures(); }
  /// The plant; its energy() holds the electrical energy only (EnergyTerms::electrical).
  [[nodiscard]] const DcMotor<Scalar>& motor() const noexcept { return motor_; }
  [[nodiscard]] const AnyController<Scalar>& controller() const noexcept { return controller_; }
  [[nodiscard]] const LoopSettings<Scalar>& settings() const noexcept { return settings_; }

 private:
  /// A loop without a schedule, sensor faults, jitter, a driver or a motor-side sensor: `run`
  /// steps it with those stages compiled out (kPlain), giving the same records.
  [[nodiscard]] bool plain() const noexcept {
    return schedule_.empty() && !injector_.has_faults() && !(settings_.jitter_s > 0.0) && !settings_.has_driver &&
           !settings_.sensor_on_motor_side;
  }

  /// Steps 0–5 of sample k with the held sensor and controller, as their own types; with kPlain
  /// (precondition: plain()) without the stages plain() excludes.
  template <bool kPlain, typename Sensor, typename Controller>
  DCSERVO_ALWAYS_INLINE SampleRecord<Scalar> step_with(Sensor& sensor, Controller& controller) noexcept {
    const double ts = settings_.sample_time_s;
    const double t = double(k_) * ts;
    bool limit_dropped = false;
    if constexpr (!kPlain) {
      const Scalar limit_before = motor_.parameters().voltage_limit_v;
      while (next_change_ < schedule_.size() && schedule_[next_change_].at_s <= t + 1e-9 * ts) {
        motor_.set_parameters(schedule_[next_change_].parameters);
        derive_first_order();
        ++next_change_;
      }
      limit_dropped = motor_.parameters().voltage_limit_v < limit_before;
    }
    const MotorState<Scalar> truth = motor_.state();
    const MotorState<Scalar> seen = !kPlain && settings_.sensor_on_motor_side ? motor_.motor_side_state() : truth;
    const InjectedMeasurement<Scalar> injected = injector_.apply(k_, sensor.sample(seen, Scalar(ts)));
    const Measurement<Scalar> measured = guard_.apply(injected.measurement);
    const auto& plant = motor_.parameters();
    const ReferenceSample<Scalar> desired = reference_table_.empty() ? sample_of_reference(k_) : reference_table_[k_];
    const ControlStep<Scalar> control =
        control_step(controller, desired, measured, previous_voltage_, Scalar(ts), plant.voltage_limit_v);
    const ReferenceSample<Scalar>& ref = control.reference;
    const Scalar command = control.command_v;
    const LimitedVoltage<Scalar>& applied = control.applied;
    const double next_offset = kPlain ? 0.0 : jitter_.next();
    const double period = kPlain ? ts : ts + next_offset - offset_s_;

    SampleRecord<Scalar> r;  // every member is set below
    r.t_s = Scalar(t);
    r.theta_ref_rad = ref.angle_rad;
    r.omega_ref_rad_per_s = ref.velocity_rad_per_s;
    r.alpha_ref_rad_per_s2 = ref.acceleration_rad_per_s2;
    r.theta_rad = truth.angle_rad;
    r.omega_rad_per_s = truth.velocity_rad_per_s;
    r.current_a = truth.current_a;
    r.theta_meas_rad = measured.angle_rad;
    r.omega_meas_rad_per_s = measured.velocity_rad_per_s;
    r.voltage_cmd_v = command;
    r.voltage_v = applied.voltage_v;
    const Scalar terminal =
        !kPlain && settings_.has_driver ? driver_terminal_voltage(applied.voltage_v, settings_.driver) : applied.voltage_v;
    r.voltage_terminal_v = terminal;
    copy_controller_signals(r, controller.signals());
    r.a_true_per_s = true_a_per_s_;
    r.b_true = true_b_;
    r.faults = (applied.non_finite_command ? kFaultNonFiniteCommand : 0u) |
               (applied.bad_limit ? kFaultBadVoltageLimit : 0u) | injected.faults |
               (!kPlain && offset_s_ != 0.0 ? kFaultSampleJitter : 0u) | (limit_dropped ? kFaultVoltageLimitDrop : 0u);
    r.period_s = Scalar(period);

    if constexpr (kPlain) {
      motor_.step(terminal, Scalar(period));
    } else if (settings_.has_driver) {
      const DelayedStep<Scalar> applied_by_driver =
          step_through_delay(motor_, previous_terminal_v_, terminal, Scalar(period), settings_.driver.delay_s);
      previous_terminal_v_ = terminal;
      if (applied_by_driver.current_limited) [[unlikely]] {
        r.voltage_terminal_v = applied_by_driver.mean_terminal_v;
        ++current_limited_samples_;
      }
    } else {
      motor_.step(terminal, Scalar(period));
    }
    offset_s_ = next_offset;
    r.energy_electrical_j = motor_.energy().electrical_j;
    metrics_.add(r, applied.saturated, ts);
    r.energy_paper_j = Scalar(metrics_.energy_paper_j());
    metrics_.set_electrical_energy_j(double(motor_.energy().electrical_j));
    previous_voltage_ = applied.voltage_v;
    ++k_;
    return r;
  }

  [[nodiscard]] ReferenceSample<Scalar> sample_of_reference(std::uint64_t k) const noexcept {
    return reference_.evaluate(Scalar(double(k) * settings_.sample_time_s));
  }

  /// A and B of Eq. 4 for the parameters in force, computed when they change, not per sample.
  void derive_first_order() noexcept {
    true_a_per_s_ = motor_.parameters().first_order_a_per_s();
    true_b_ = motor_.parameters().first_order_b_rad_per_s2_per_v();
  }

  LoopSettings<Scalar> settings_;
  DcMotor<Scalar> motor_;
  AnySensor<Scalar> sensor_;
  Reference<Scalar> reference_;
  std::span<const ReferenceSample<Scalar>> reference_table_{};
  AnyController<Scalar> controller_;
  std::span<const PlantChange<Scalar>> schedule_;
  SensorFaultInjector<Scalar> injector_;
  MeasurementGuard<Scalar> guard_;
  SampleJitter jitter_;
  double offset_s_ = 0.0;  // δ_k of the current sample
  std::uint64_t sample_count_ = 0;
  MetricsAccumulator metrics_;
  std::uint64_t k_ = 0;
  std::uint64_t current_limited_samples_ = 0;
  std::size_t next_change_ = 0;
  Scalar previous_voltage_ = Scalar(0);
  Scalar previous_terminal_v_ = Scalar(0);  // with a driver: held over its delay (driver.hpp)
  Scalar true_a_per_s_ = Scalar(0), true_b_ = Scalar(0);
};

}  // namespace dcservo
