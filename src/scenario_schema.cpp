// The scenario key table. Numeric defaults here must equal the core's struct
// defaults (tests/scenario_schema_test.cpp checks them against each other).
#include "dcservo/io/scenario_schema.hpp"

#include <array>
#include <cmath>
#include <sstream>

namespace dcservo::io {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.141592653589793;
using K = ValueKind;

constexpr KeySpec num(std::string_view section, std::string_view key, double lo, double hi, bool lo_open,
                      bool hi_open, double def, std::string_view doc, std::string_view applies = {}) {
  KeySpec s{section, key, K::number};
  s.min = lo; s.max = hi; s.min_open = lo_open; s.max_open = hi_open;
  s.default_number = def; s.doc = doc; s.applies_to = applies;
  return s;
}
constexpr KeySpec opt_num(std::string_view section, std::string_view key, double lo, double hi, bool lo_open,
                          std::string_view doc, std::string_view applies = {}) {
  KeySpec s = num(section, key, lo, hi, lo_open, false, 0.0, doc, applies);
  s.default_text = "(unchanged)";
  return s;
}
constexpr KeySpec integer(std::string_view section, std::string_view key, double lo, double hi, double def,
                          std::string_view doc) {
  KeySpec s{section, key, K::integer};
  s.min = lo; s.max = hi; s.default_number = def; s.doc = doc;
  return s;
}
constexpr KeySpec str(std::string_view section, std::string_view key, std::string_view choices,
                      std::string_view def, std::string_view doc, bool required = false,
                      std::string_view applies = {}) {
  KeySpec s{section, key, K::string};
  s.choices = choices; s.default_text = def; s.doc = doc; s.required = required; s.applies_to = applies;
  return s;
}
constexpr KeySpec boolean(std::string_view section, std::string_view key, bool def, std::string_view doc,
                          std::string_view applies = {}) {
  KeySpec s{section, key, K::boolean};
  s.default_number = def ? 1.0 : 0.0; s.doc = doc; s.applies_to = applies;
  return s;
}
constexpr KeySpec pair(std::string_view section, std::string_view key, double lo, double hi, bool lo_open,
                       bool hi_open, double d1, double d2, std::string_view doc, std::string_view applies = {}) {
  KeySpec s{section, key, K::number_pair};
  s.min = lo; s.max = hi; s.min_open = lo_open; s.max_open = hi_open;
  s.default_number = d1; s.default_second = d2; s.doc = doc; s.applies_to = applies;
  return s;
}

constexpr std::string_view kSmc = "smc-fixed|smc-adaptive";

const std::array kSchema = {
    // top level
    str("", "name", "", "(file name)", "Scenario name, shown in tables and summary.json."),
    num("", "duration_s", 0, 1e6, true, false, 10.0, "Simulated time."),
    num("", "sample_time_s", 0, 1, true, false, 1e-3, "Controller period Ts."),
    integer("", "substeps", 1, 100000, 10, "RK4 steps per controller period; r·Ts/substeps must be ≤ 2.5, r = max(R/L, (b + τ_c/ω_ε)/J)."),
    str("", "integrator", "auto|exact-zoh|rk4", "auto", "Plant integration: the exact zero-order-hold solution (linear plant; falls back to RK4 while coulomb_friction_nm > 0), RK4 with substeps, or auto: exact ZOH unless coulomb_friction_nm > 0 throughout or jitter_s > 0, then RK4. summary.json names the one that ran."),
    // plant
    str("plant", "preset", "qube-servo-2", "qube-servo-2", "Motor preset (docs/model.md §1)."),
    str("plant", "attachment", "none|disk", "none", "Attachment on the hub."),
    num("plant", "resistance_ohm", 0, kInf, true, false, 8.4, "Armature resistance R."),
    num("plant", "inductance_h", 0, kInf, true, false, 1.16e-3, "Armature inductance L."),
    num("plant", "torque_constant_nm_per_a", 0, kInf, true, false, 0.042, "Torque constant k_t."),
    num("plant", "backemf_constant_v_s_per_rad", 0, kInf, true, false, 0.042, "Back-EMF constant k_m."),
    num("plant", "rotor_inertia_kgm2", 0, kInf, true, false, 4.0e-6, "Rotor inertia J_m."),
    num("plant", "hub_mass_kg", 0, kInf, false, false, 0.0106, "Hub mass (J_h = ½ m r²)."),
    num("plant", "hub_radius_m", 0, kInf, false, false, 0.0111, "Hub radius."),
    num("plant", "disk_mass_kg", 0, kInf, false, false, 0.053, "Disk mass (J_d = ½ m r²)."),
    num("plant", "disk_radius_m", 0, kInf, false, false, 0.0248, "Disk radius."),
    num("plant", "added_inertia_kgm2", 0, kInf, false, false, 0.0, "Extra inertia turning with the rotor."),
    num("plant", "viscous_friction_nm_s_per_rad", 0, kInf, false, false, 0.0, "Viscous friction b."),
    num("plant", "coulomb_friction_nm", 0, kInf, false, false, 0.0, "Coulomb friction τ_c."),
    num("plant", "coulomb_smoothing_rad_per_s", 0, kInf, true, false, 1e-3, "ω_ε of τ_c·tanh(ω/ω_ε)."),
    num("plant", "load_torque_nm", -kInf, kInf, false, false, 0.0, "Constant load torque opposing positive motion."),
    num("plant", "voltage_limit_v", 0, kInf, true, false, 5.0, "Input limit ±V_max."),
    // plant.schedule
    num("plant.schedule", "at_s", 0, kInf, false, false, 0.0, "Time from which the change applies (first sample at or after it)."),
    str("plant.schedule", "attachment", "none|disk", "(unchanged)", "New attachment."),
    opt_num("plant.schedule", "added_inertia_kgm2", 0, kInf, false, "New added inertia."),
    opt_num("plant.schedule", "load_torque_nm", -kInf, kInf, false, "New load torque."),
    opt_num("plant.schedule", "voltage_limit_v", 0, kInf, true, "New input limit (e.g. a supply drop)."),
    opt_num("plant.schedule", "viscous_friction_nm_s_per_rad", 0, kInf, false, "New viscous friction."),
    opt_num("plant.schedule", "coulomb_friction_nm", 0, kInf, false, "New Coulomb friction."),
    // sensor
    str("sensor", "model", "ideal|encoder", "ideal", "Sensor model (docs/model.md §2)."),
    integer("sensor", "counts_per_rev", 1, 1e9, 2048, "Encoder counts per revolution (quadrature)."),
    num("sensor", "velocity_cutoff_rad_per_s", 0, kInf, true, false, 50.0, "ω_c of the velocity filter ω_c s/(s+ω_c)."),
    num("sensor", "noise_std_rad", 0, kInf, false, false, 0.0, "Gaussian angle noise added before quantisation."),
    integer("sensor", "noise_seed", 0, 9.007199254740992e15, 1, "Seed of the noise generator."),
    num("sensor", "jitter_s", 0, kInf, false, false, 0.0, "Sample-time jitter: each sampling instant is off by δ_k uniform in [−jitter_s, jitter_s] (< sample_time_s/2); the controller assumes Ts. Every jittered sample is flagged."),
    integer("sensor", "jitter_seed", 0, 9.007199254740992e15, 1, "Seed of the jitter generator."),
    // sensor.fault: injected between the sensor and the controller
    num("sensor.fault", "at_s", 0, kInf, false, false, 0.0, "Time of the first faulty sample (first sample at or after it). Required."),
    num("sensor.fault", "duration_s", 0, kInf, false, false, 0.0, "How long the fault lasts; 0 means one sample."),
    str("sensor.fault", "kind", "nan|inf|-inf|stuck|glitch", "", "nan/inf/-inf: the signal reads that value; stuck: the measurement repeats the last good one; glitch: the angle jumps by glitch_counts.", true),
    str("sensor.fault", "signal", "both|angle|velocity", "both", "Which signal a nan/inf/-inf fault corrupts."),
    num("sensor.fault", "glitch_counts", -kInf, kInf, false, false, 100.0, "Encoder count jump of a glitch (× 2π/counts_per_rev rad)."),
    // reference
    str("reference", "type", "ramp|sine|step", "ramp", "Reference shape (docs/model.md §3)."),
    num("reference", "slope_rad_per_s", -kInf, kInf, false, false, kPi / 2, "Ramp slope."),
    num("reference", "amplitude_rad", -kInf, kInf, false, false, kPi / 2, "Sine amplitude (default π/2) or step height (default 1 rad)."),
    num("reference", "frequency_hz", 0, kInf, false, false, 0.5, "Sine frequency."),
    num("reference", "phase_rad", -kInf, kInf, false, false, 0.0, "Sine phase."),
    num("reference", "rise_time_s", 0, kInf, false, false, 0.0, "Step smoothing time (minimum-jerk); 0 for an ideal step."),
    num("reference", "start_s", 0, kInf, false, false, 0.0, "Time the component starts."),
    num("reference", "offset_rad", -kInf, kInf, false, false, 0.0, "Constant added to the reference."),
    // reference.add: further components, summed
    str("reference.add", "type", "ramp|sine|step", "", "Shape of an added component.", true),
    num("reference.add", "slope_rad_per_s", -kInf, kInf, false, false, kPi / 2, "Ramp slope."),
    num("reference.add", "amplitude_rad", -kInf, kInf, false, false, kPi / 2, "Sine amplitude (default π/2) or step height (default 1 rad)."),
    num("reference.add", "frequency_hz", 0, kInf, false, false, 0.5, "Sine frequency."),
    num("reference.add", "phase_rad", -kInf, kInf, false, false, 0.0, "Sine phase."),
    num("reference.add", "rise_time_s", 0, kInf, false, false, 0.0, "Step smoothing time."),
    num("reference.add", "start_s", 0, kInf, false, false, 0.0, "Time the component starts."),
    // controller
    str("controller", "type", "smc-fixed|smc-adaptive|pid|lqr", "", "Controller kind.", true),
    str("controller", "name", "", "(type)", "Label in tables, summary.json and the CSV file name."),
    num("controller", "c", 0, kInf, true, false, 20.0, "Sliding surface slope c (σ = e₂ + c e₁).", kSmc),
    num("controller", "rho", 0, kInf, false, false, 200.0, "Fixed switching gain ρ.", "smc-fixed"),
    num("controller", "r", 0, kInf, false, false, 0.5, "Increase ratio r of the self-tuning rule.", "smc-adaptive"),
    num("controller", "alpha", 0, kInf, false, false, 20.0, "Reduction α of the self-tuning rule.", "smc-adaptive"),
    num("controller", "rho_min", 0, kInf, false, false, 20.0, "Lower bound ρ_min of the self-tuned ρ.", "smc-adaptive"),
    num("controller", "kp", -kInf, kInf, false, false, 5.5, "Proportional gain k_p [V/rad].", "pid"),
    num("controller", "ki", -kInf, kInf, false, false, 10.0, "Integral gain k_i [V/(rad·s)].", "pid"),
    num("controller", "kd", -kInf, kInf, false, false, 0.25, "Derivative gain k_d [V·s/rad].", "pid"),
    boolean("controller", "anti_windup", false, "Conditional integration at the voltage limit.", "pid"),
    pair("controller", "q", 0, kInf, false, false, 1000.0, 1.0, "LQR state weights Q = diag(q₁, q₂).", "lqr"),
    num("controller", "r_weight", 0, kInf, true, false, 1.0, "LQR input weight R.", "lqr"),
    // controller.estimator
    str("controller.estimator", "method", "paper|robust", "paper", "Estimator: `paper` is Eqs. 5–15 as published; `robust` is docs/robust-estimation.md.", false, kSmc),
    pair("controller.estimator", "forgetting", 0, 1, true, false, 0.995, 0.995, "paper: forgetting factors λ₁, λ₂.", kSmc),
    pair("controller.estimator", "initial_estimate", -kInf, kInf, false, false, 1.0, 100.0, "θ̂(0) = [Â, B̂].", kSmc),
    pair("controller.estimator", "initial_covariance", 0, kInf, true, false, 1e4, 1e8, "paper: P(0) per parameter.", kSmc),
    pair("controller.estimator", "covariance_max", 0, kInf, true, false, 1e4, 1e8, "paper: upper bound of P_i (no windup at rest).", kSmc),
    num("controller.estimator", "b_min", 0, kInf, true, false, 1.0, "B̂ used by the law is projected to ≥ b_min (robust: also B̂ itself).", kSmc),
    num("controller.estimator", "b_max", 0, kInf, true, false, kInf, "B̂ used by the law is projected to ≤ b_max (robust: also B̂ itself).", kSmc),
    num("controller.estimator", "filter_bandwidth_rad_per_s", 0, kInf, true, false, 10.0, "robust: λ_f of the state-variable filter λ_f²/(s+λ_f)².", kSmc),
    num("controller.estimator", "directional_forgetting", 0, 1, true, false, 0.995, "robust: λ, the share of information kept along each new regressor.", kSmc),
    num("controller.estimator", "initial_load_estimate", -kInf, kInf, false, false, 0.0, "robust: d̂(0) [rad/s²].", kSmc),
    pair("controller.estimator", "prior_covariance", 0, kInf, true, false, 100.0, 1e4, "robust: P₀ of Â, B̂ (the prior; P never exceeds it).", kSmc),
    num("controller.estimator", "load_prior_covariance", 0, kInf, true, false, 1e4, "robust: P₀ of d̂.", kSmc),
    num("controller.estimator", "information_trace_max", 0, kInf, true, false, 1e9, "robust: bound on the trace of the information above the prior.", kSmc),
    pair("controller.estimator", "a_bounds", 0, kInf, false, false, 0.0, 1e4, "robust: Â is projected to [a_min, a_max] [1/s].", kSmc),
    num("controller.estimator", "load_max_rad_per_s2", 0, kInf, false, false, 1e5, "robust: |d̂| is projected to ≤ this.", kSmc),
    num("controller.estimator", "voltage_gate_v", 0, kInf, false, false, 0.002, "robust: no update while |v_f| and |ω_f| are both below their gates.", kSmc),
    num("controller.estimator", "velocity_gate_rad_per_s", 0, kInf, false, false, 0.05, "robust: velocity gate of the excitation test.", kSmc),
    num("controller.estimator", "load_highpass_rad_per_s", 0, kInf, false, false, 2.0, "robust: λ_h of the high-pass that keeps a constant load out of the (A, B) regression; 0 puts d̂ into the regression.", kSmc),
    num("controller.estimator", "load_filter_bandwidth_rad_per_s", 0, kInf, false, false, 0.0, "robust: λ_d of the second state-variable filter d̂ is computed from; 0 uses λ_f.", kSmc),
    num("controller.estimator", "load_step_threshold", 0, kInf, false, false, 0.0, "robust: κ_d of the load-step guard, no (A, B) update while |d̂ − d̄| > κ_d·RMS; 0 disables it.", kSmc),
    boolean("controller.estimator", "restart_filters_on_change", false, "robust: on a detected change of (A, B), start the λ_f filters again from that sample (with ω₀ for their free response) so the regression sees the new plant only.", kSmc),
    num("controller.estimator", "load_step_ratio", 0, kInf, false, false, 0.1, "robust: a detected change with |d̂ − d̄| > this·(|Â ω_f| + |B̂ v_f|) (d̂ from the λ_f filters) is taken for a load step (information reset outside the load-step guard, no filter restart).", kSmc),
    num("controller.estimator", "outlier_threshold", 0, kInf, true, false, 4.0, "robust: prediction errors are clipped to ± this many running RMS.", kSmc),
    num("controller.estimator", "glitch_threshold_rad", 0, kInf, true, false, 0.05, "robust: an angle this far from its prediction is rejected.", kSmc),
    num("controller.estimator", "max_glitch_run_s", 0, kInf, false, false, 0.003, "robust: a run of rejected glitches longer than this [s] is a real jump of the angle: the filters restart there.", kSmc),
    num("controller.estimator", "settle_time_constants", 0, kInf, false, false, 6.0, "robust: after a fault restart or a glitch, no update for this many 1/λ_f.", kSmc),
    num("controller.estimator", "change_threshold", 1, kInf, true, false, 6.0, "robust: a change is detected when the running mean of ε̃²/s² exceeds this.", kSmc),
    num("controller.estimator", "change_memory_s", 0, kInf, true, false, 0.05, "robust: time constant [s] of the change detector's running mean (≥ sample_time_s).", kSmc),
    num("controller.estimator", "change_holdoff_s", 0, kInf, false, false, 0.3, "robust: no second detection within this time [s] of samples the detector sees; also the load-step guard's pause after the start and a change restart.", kSmc),
    num("controller.estimator", "restart_settle_level", 0, 1, true, true, 0.5, "robust: after a change restart, no update until c_f has risen to this level.", kSmc),
    boolean("controller.estimator", "load_feedforward", false, "robust: d̂ as equivalent control, v = (c e₂ + d̂ + ρ sgn σ)/B̂ (extension of Eq. 30); D then leaves d̂ out.", kSmc),
    boolean("controller.estimator", "load_in_self_tuning", true, "robust: the self-tuning rule uses D = ω̇_d + Â ω_m + d̂ (extension of Eq. 31).", "smc-adaptive"),
};

std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

}  // namespace

std::string bar_list(std::string_view choices) {
  std::string out;
  for (char c : choices) out += (c == '|') ? std::string(", ") : std::string(1, c);
  return out;
}

std::span<const KeySpec> scenario_schema() noexcept { return kSchema; }

const KeySpec* find_key(std::string_view section, std::string_view key) noexcept {
  for (const auto& s : kSchema)
    if (s.section == section && s.key == key) return &s;
  return nullptr;
}

std::string allowed_text(const KeySpec& s) {
  switch (s.kind) {
    case ValueKind::string: {
      if (s.choices.empty()) return "any string";
      return "one of: " + bar_list(s.choices);
    }
    case ValueKind::boolean: return "true or false";
    case ValueKind::integer:
      return "integer in [" + number_text(s.min) + ", " + number_text(s.max) + "]";
    case ValueKind::number:
    case ValueKind::number_pair: {
      std::string range = std::string(s.min_open ? "(" : "[") + number_text(s.min) + ", " +
                          number_text(s.max) + (s.max_open || std::isinf(s.max) ? ")" : "]");
      if (std::isinf(s.min)) range[0] = '(';
      return s.kind == ValueKind::number_pair ? "two numbers, each in " + range : "number in " + range;
    }
  }
  return {};
}

std::string default_as_text(const KeySpec& s) {
  if (!s.default_text.empty() || s.kind == ValueKind::string) return s.required ? "(required)" : std::string(s.default_text);
  switch (s.kind) {
    case ValueKind::boolean: return s.default_number != 0 ? "true" : "false";
    case ValueKind::number_pair: return "[" + number_text(s.default_number) + ", " + number_text(s.default_second) + "]";
    default: return number_text(s.default_number);
  }
}

std::string schema_markdown() {
  std::ostringstream os;
  os << "# Scenario keys\n\n"
        "Generated by `dcservo keys` from the schema in `src/scenario_schema.cpp`; "
        "`tests/scenario_schema_test.cpp` fails when this file is out of date.\n"
        "Units are in the key names. An unknown key, or a key that does not apply to the "
        "controller's type, is an error naming its line.\n";
  std::string_view current = "\x01";
  for (const auto& s : kSchema) {
    if (s.section != current) {
      current = s.section;
      std::string title = current.empty() ? std::string("top level") : "[" + std::string(current) + "]";
      if (current == "plant.schedule" || current == "reference.add" || current == "controller" ||
          current == "sensor.fault")
        title = "[[" + std::string(current) + "]]";
      os << "\n## " << title << "\n\n| key | allowed | default | applies to | meaning |\n|---|---|---|---|---|\n";
    }
    os << "| `" << s.key << "` | " << allowed_text(s) << " | " << default_as_text(s) << " | "
       << (s.applies_to.empty() ? std::string("all") : bar_list(s.applies_to)) << " | " << s.doc << " |\n";
  }
  return os.str();
}

}  // namespace dcservo::io
