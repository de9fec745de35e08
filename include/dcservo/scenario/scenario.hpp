// dcservo/scenario/scenario.hpp — a scenario file (docs/model.md §10) resolved into
// the numeric core's parameter types, and the loader that validates it.
//
// Loading reads the TOML with toml++, checks every key against the fields of
// the parameter structs (parameter_fields.hpp, composed into sections in
// src/scenario_sections.hpp: names, types, ranges, defaults, where each
// applies) and the rules between keys (check_relations), and throws
// ConfigError with file, line, key and the allowed range on the first
// problem. A loaded Scenario is valid: building and running it cannot fail.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "dcservo/closed_loop.hpp"
#include "dcservo/datasheet_motor.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/motion_profile.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sensor_faults.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo::io {

enum class ControllerType { smc_fixed, smc_adaptive, pid, lqr };
constexpr std::array<EnumText<ControllerType>, 4> enum_table(EnumTag<ControllerType>) noexcept {
  return {{{"smc-fixed", ControllerType::smc_fixed},
           {"smc-adaptive", ControllerType::smc_adaptive},
           {"pid", ControllerType::pid},
           {"lqr", ControllerType::lqr}}};
}
enum class SensorModel { ideal, encoder };
constexpr std::array<EnumText<SensorModel>, 2> enum_table(EnumTag<SensorModel>) noexcept {
  return {{{"ideal", SensorModel::ideal}, {"encoder", SensorModel::encoder}}};
}
enum class PlantPreset { qube_servo_2, srv02_high_gear, srv02_low_gear };
constexpr std::array<EnumText<PlantPreset>, 3> enum_table(EnumTag<PlantPreset>) noexcept {
  return {{{"qube-servo-2", PlantPreset::qube_servo_2},
           {"srv02-high-gear", PlantPreset::srv02_high_gear},
           {"srv02-low-gear", PlantPreset::srv02_low_gear}}};
}
/// [sensor] mount: where the encoder turns (docs/model.md §2).
enum class SensorMount { output, motor };
constexpr std::array<EnumText<SensorMount>, 2> enum_table(EnumTag<SensorMount>) noexcept {
  return {{{"output", SensorMount::output}, {"motor", SensorMount::motor}}};
}

/// The `integrator` key: a core Integrator, or auto (exact ZOH where the plant
/// is linear over the sample and there is no jitter, else RK4; docs/model.md §1).
enum class IntegratorChoice { automatic, exact_zoh, rk4 };
constexpr std::array<EnumText<IntegratorChoice>, 3> enum_table(EnumTag<IntegratorChoice>) noexcept {
  return {{{"auto", IntegratorChoice::automatic}, {"exact-zoh", IntegratorChoice::exact_zoh}, {"rk4", IntegratorChoice::rk4}}};
}

[[nodiscard]] constexpr std::string_view to_string(ControllerType t) noexcept { return enum_text(t); }
[[nodiscard]] constexpr std::string_view to_string(SensorModel m) noexcept { return enum_text(m); }

/// A [[controller]] table as written: the keys of every type, which is the
/// section's schema (scenario_sections.hpp). The loader reads it and keeps
/// the parameters its `type` selects in a ControllerSpec.
struct ControllerKeys {
  ControllerType type = ControllerType::smc_adaptive;
  std::string name;
  PidParameters<double> pid{};
  LqrWeights<double> lqr_weights{};
  SlidingModeParameters<double> smc{};
};

/// An LQR: the weights as written and K solved from them at load time (nominal_lqr).
struct LqrSpec {
  LqrWeights<double> weights{};
  LqrParameters<double> gains{};
};

/// The parameters of one controller type; smc-fixed and smc-adaptive are one
/// alternative, told apart by SlidingModeParameters::mode.
using ControllerParameters = std::variant<PidParameters<double>, LqrSpec, SlidingModeParameters<double>>;

/// One controller of a scenario: its name and the parameters of its type.
struct ControllerSpec {
  std::string name;
  ControllerParameters parameters{SlidingModeParameters<double>{}};

  [[nodiscard]] ControllerType type() const noexcept {
    if (std::holds_alternative<PidParameters<double>>(parameters)) return ControllerType::pid;
    if (std::holds_alternative<LqrSpec>(parameters)) return ControllerType::lqr;
    return std::get<SlidingModeParameters<double>>(parameters).mode == SwitchingGainMode::fixed
               ? ControllerType::smc_fixed
               : ControllerType::smc_adaptive;
  }
  /// The parameters of the type, or nullptr for another type.
  [[nodiscard]] PidParameters<double>* pid() noexcept { return std::get_if<PidParameters<double>>(&parameters); }
  [[nodiscard]] const PidParameters<double>* pid() const noexcept { return std::get_if<PidParameters<double>>(&parameters); }
  [[nodiscard]] LqrSpec* lqr() noexcept { return std::get_if<LqrSpec>(&parameters); }
  [[nodiscard]] const LqrSpec* lqr() const noexcept { return std::get_if<LqrSpec>(&parameters); }
  [[nodiscard]] SlidingModeParameters<double>* smc() noexcept { return std::get_if<SlidingModeParameters<double>>(&parameters); }
  [[nodiscard]] const SlidingModeParameters<double>* smc() const noexcept {
    return std::get_if<SlidingModeParameters<double>>(&parameters);
  }
};

/// The spec a [[controller]] table describes (the LQR gain not yet solved).
[[nodiscard]] ControllerSpec controller_spec(const ControllerKeys& keys);
/// The table that describes a spec: its type's keys, every other key at its default.
[[nodiscard]] ControllerKeys controller_keys(const ControllerSpec& spec);

/// The geometry [plant] derives J from: J = J_m + ½ m_h r_h² + ½ m_d r_d² (disk attached) + J_added.
struct PlantInertia {
  double rotor_inertia_kgm2 = QubeServo2::rotor_inertia_kgm2;
  double hub_mass_kg = QubeServo2::hub_mass_kg;
  double hub_radius_m = QubeServo2::hub_radius_m;
  double disk_mass_kg = QubeServo2::disk_mass_kg;
  double disk_radius_m = QubeServo2::disk_radius_m;
  double added_inertia_kgm2 = 0.0;
  [[nodiscard]] double total(Attachment attachment) const noexcept;
};

struct SensorSpec {
  SensorModel model = SensorModel::ideal;
  /// Encoder on the output or on the motor shaft (N × counts_per_rev per output turn).
  SensorMount mount = SensorMount::output;
  EncoderParameters<double> encoder{};
  /// Sample-time jitter (sensor_faults.hpp): max |δ_k| [s] and seed.
  double jitter_s = 0.0;
  std::uint64_t jitter_seed = 1;
  /// Counts per output turn (Scenario::counts_per_output_rev), set by the loader; the simulated encoder's resolution.
  int counts_per_output_rev = 0;  // 0: encoder.counts_per_rev
  /// [[sensor.fault]] in sample indices, sorted by first sample.
  std::vector<SensorFault> faults;
};

/// One [[sensor.fault]] as written (times in seconds); the loader turns it into a SensorFault.
struct FaultSpec {
  double at_s = 0.0;
  double duration_s = 0.0;
  SensorFaultKind kind = SensorFaultKind::nan;
  FaultSignal signal = FaultSignal::both;
  double glitch_counts = 100.0;
};

/// [reference]: the first component, the constant offset, and the keys of
/// the move and table types and of the per-move figures.
struct ReferenceSpec {
  ReferenceComponent<double> component{};
  double offset_rad = 0.0;
  MotionLimits limits{};
  std::string path;
  double settling_band_fraction = 0.02;
};

/// What a move or table reference holds, prepared at load time and shared
/// (read-only) by every copy of the Scenario: the Reference's spans point here.
struct PreparedReference {
  std::vector<Waypoint> waypoints;
  std::vector<ProfilePhase> phases;
  std::vector<SegmentTiming> segments;  // move: one per waypoint
  std::vector<TablePoint> table;
  std::string table_path;    // as written in the scenario
  std::string table_digest;  // "fnv1a64:<16 hex digits>" of the CSV's bytes
  bool table_has_velocity = false;
};

struct Scenario {
  std::string name;
  std::string source;  // file name or label, for messages
  std::string toml_text;  // the TOML it was loaded from (provenance.hpp resolves every key from it)
  double duration_s = 10.0;
  double sample_time_s = 1e-3;
  int substeps = 10;
  IntegratorChoice integrator_choice = IntegratorChoice::automatic;
  Integrator integrator = Integrator::rk4;  // what runs: integrator_choice resolved at load time
  PlantPreset preset = PlantPreset::qube_servo_2;
  Attachment attachment = Attachment::none;
  PlantInertia inertia{};
  /// [plant]'s motor keys as written (motor side; inertia_kgm2 is J_m = rotor_inertia_kgm2).
  MotorParameters<double> motor_side{};
  /// The gear keys of [plant] (drivetrain.hpp).
  Drivetrain<double> drivetrain{};
  /// [plant.datasheet], applied before the [plant] keys when has_datasheet.
  DatasheetMotor<double> datasheet{};
  bool has_datasheet = false;
  /// The plant that runs: motor_side reflected to the output shaft with the
  /// attachment and added inertia (reflect_to_output), then the schedule.
  MotorParameters<double> motor{};
  /// The nominal plant (docs/model.md §8): motor reflected without attachment,
  /// added inertia or schedule, or the [design_plant] table's when it is written
  /// (has_design_plant). The LQR's design model and Eq. 40's R and k_m.
  MotorParameters<double> nominal{};
  bool has_design_plant = false;
  /// [driver] (driver.hpp), supply resolved; has_driver when the table is written.
  DriverParameters<double> driver{};
  bool has_driver = false;
  std::vector<PlantChange<double>> schedule;
  SensorSpec sensor{};
  Reference<double> reference{};
  ReferenceKind reference_type = ReferenceKind::ramp;
  /// Half-width of the settling band of the per-move figures, as a fraction of each move's distance.
  double settling_band_fraction = 0.02;
  /// Move profile or table of `reference` (null for the other types).
  std::shared_ptr<const PreparedReference> prepared_reference;
  std::vector<ControllerSpec> controllers;

  [[nodiscard]] LoopSettings<double> loop_settings() const noexcept;
  /// The segments of the per-move figures (move_figures.hpp): one per
  /// waypoint of a move, one per step component of a step reference (from
  /// start_s until the next step starts), none for other types; the last ends at duration_s.
  [[nodiscard]] std::vector<SegmentTiming> move_segments() const;
  /// A gear or a [driver]: the CSV adds voltage_terminal_v (docs/model.md §10).
  [[nodiscard]] bool has_terminal_voltage() const noexcept { return has_driver || !drivetrain.direct(); }
  /// The two-mass split of the drivetrain (drivetrain.hpp; inactive when rigid).
  [[nodiscard]] Compliance<double> compliance() const noexcept;
  /// Encoder counts per output turn: counts_per_rev, × N for a motor-side encoder (rounded).
  [[nodiscard]] int counts_per_output_rev() const noexcept;
};

/// The plant on the output shaft for this attachment and added inertia:
/// [plant]'s motor side reflected through its drivetrain (drivetrain.hpp),
/// the hub, attachment and added inertia on the output, V_max at most the driver's supply.
[[nodiscard]] MotorParameters<double> output_plant(const Scenario& sc, Attachment attachment, double added_inertia_kgm2);

/// Whether a scenario may extend others (docs/scenario.md, "Extending a scenario").
enum class ExtendsPolicy { resolve, refuse };
/// At most this many levels of `extends` above a scenario.
inline constexpr int kMaxExtendsDepth = 8;

/// Loads and validates a scenario file. Throws ConfigError.
[[nodiscard]] Scenario load_scenario_file(const std::string& path);
/// Same, from TOML text; `source_name` stands for the file in messages, and
/// its folder is where relative `extends` paths start (refuse: `extends` is an
/// error, for text that must stand alone, such as a fuzzer's).
[[nodiscard]] Scenario load_scenario_string(std::string_view toml_text, const std::string& source_name,
                                            ExtendsPolicy extends = ExtendsPolicy::resolve);

/// Re-validates everything a scenario's run depends on (after programmatic
/// edits such as the paper command's sensor profile). Pure: it checks and
/// derives nothing (no Riccati solve). Throws ConfigError.
void validate(const Scenario& s);

/// Derives what the keys determine, as a load does once: each LQR's K from its
/// weights and s.nominal (nominal_lqr, docs/model.md §8). Call it after editing
/// LQR weights or the nominal plant. Throws ConfigError if a Riccati equation
/// has no stabilising solution.
void resolve(Scenario& s);

/// Continuous Riccati solves by nominal_lqr in this process (a counter for
/// tests: a load solves once per LQR controller).
[[nodiscard]] std::uint64_t riccati_solves() noexcept;

/// LQR gain for the paper's error model with the nominal plant `nominal`
/// (docs/model.md §8: A_n, B_n of Eq. 4 from it). Throws ConfigError if the
/// Riccati equation has no stabilising solution for these weights.
[[nodiscard]] LqrParameters<double> nominal_lqr(const LqrWeights<double>& weights, const MotorParameters<double>& nominal,
                                                const std::string& source);
/// Same with the qube-servo-2 preset's nominal plant (no attachment).
[[nodiscard]] LqrParameters<double> nominal_lqr(const LqrWeights<double>& weights, const std::string& source);

/// The nominal plant of a preset (no attachment), reflected: what nominal_lqr designs on.
[[nodiscard]] MotorParameters<double> preset_nominal_plant(PlantPreset preset);

}  // namespace dcservo::io
