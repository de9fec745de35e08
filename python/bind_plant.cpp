// python/bind_plant.cpp — step-level plant, sensors, references and the
// voltage limit (double precision), for writing one's own loop.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_common.hpp"

#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace dcservo::python {

using namespace pybind11::literals;

namespace {
// Keyword defaults are the structs' member initialisers.
const EncoderParameters<double> kEncoder{};
const ReferenceComponent<double> kComponent{};

void bind_compliance(py::module_& m) {
  py::class_<Compliance<double>>(m, "Compliance",
                                 "A compliant (two-mass) drive: the rotor side on the output scale (J_m', b_m') and "
                                 "the shaft (k, c) between it and the load (docs/model.md §1, Compliant drive).")
      .def(py::init([](double jm, double bm, double k, double c, double backlash) {
             if (!(jm > 0.0)) bad("motor_side_inertia_kgm2 = " + num(jm) + " (allowed: > 0)");
             if (!(bm >= 0.0)) bad("motor_side_viscous_nm_s_per_rad = " + num(bm) + " (allowed: ≥ 0)");
             if (!(k > 0.0)) bad("stiffness_nm_per_rad = " + num(k) + " (allowed: > 0, inf for rigid)");
             if (!(c >= 0.0) || !std::isfinite(c)) bad("damping_nm_s_per_rad = " + num(c) + " (allowed: ≥ 0, finite)");
             if (!(backlash >= 0.0) || !std::isfinite(backlash)) bad("backlash_rad = " + num(backlash) + " (allowed: ≥ 0, finite)");
             if (backlash > 0.0 && std::isfinite(k)) bad("backlash_rad with a finite stiffness_nm_per_rad is not yet supported");
             return Compliance<double>{jm, bm, k, c, backlash};
           }),
           "motor_side_inertia_kgm2"_a, "motor_side_viscous_nm_s_per_rad"_a = 0.0,
           "stiffness_nm_per_rad"_a = std::numeric_limits<double>::infinity(), "damping_nm_s_per_rad"_a = 0.0,
           "backlash_rad"_a = 0.0)
      .def_readonly("motor_side_inertia_kgm2", &Compliance<double>::motor_side_inertia_kgm2)
      .def_readonly("motor_side_viscous_nm_s_per_rad", &Compliance<double>::motor_side_viscous_nm_s_per_rad)
      .def_readonly("stiffness_nm_per_rad", &Compliance<double>::stiffness_nm_per_rad)
      .def_readonly("damping_nm_s_per_rad", &Compliance<double>::damping_nm_s_per_rad)
      .def_readonly("backlash_rad", &Compliance<double>::backlash_rad)
      .def_property_readonly("active", &Compliance<double>::active)
      .def_property_readonly("has_play", &Compliance<double>::has_play)
      .def("resonance_rad_per_s", &Compliance<double>::resonance_rad_per_s, "total_inertia_kgm2"_a)
      .def("generator",
           [](const Compliance<double>& c, const MotorParameters<double>& p) {
             if (!c.active() || !(p.inertia_kgm2 > c.motor_side_inertia_kgm2))
               bad("a compliant drive needs a finite stiffness and J_eq > motor_side_inertia_kgm2");
             const auto f = two_mass_generator(p, c);
             std::vector<std::vector<double>> out;
             for (const auto& row : f) out.emplace_back(row.begin(), row.end());
             return out;
           },
           "parameters"_a, "F on z = [ω_m, i, ω_l, δ, v, 1] for the reflected plant (drivetrain.hpp).");

}

/// What of the driver and the drivetrain acts inside the plant: the current limit, a compliant drive, backlash.
void bind_motor_drive(py::class_<DcMotor<double>>& motor) {
  motor
      .def("set_current_limit",
           [](DcMotor<double>& d, double limit_a) {
             if (!(limit_a > 0.0)) bad("current_limit_a = " + num(limit_a) + " (allowed: > 0, or inf for none)");
             d.set_current_limit(limit_a);
           },
           "current_limit_a"_a,
           "The driver's current limit I_max [A] from now on: it holds abs(i) ≤ I_max by lowering the voltage it "
           "applies (docs/model.md §1, Driver current limit); inf: none.")
      .def_property_readonly("current_limit_a", &DcMotor<double>::current_limit_a)
      .def("set_compliance",
           [](DcMotor<double>& d, const Compliance<double>& c) {
             if (!(d.parameters().inertia_kgm2 > c.motor_side_inertia_kgm2))
               bad("J_eq = " + num(d.parameters().inertia_kgm2) + " must exceed motor_side_inertia_kgm2 = " +
                   num(c.motor_side_inertia_kgm2));
             if (d.parameters().has_coulomb_friction())
               bad("a compliant drive with Coulomb or static friction is not yet supported");
             d.set_compliance(c);
           },
           "compliance"_a, "A compliant (two-mass) drive from now on (exact ZOH; docs/model.md §1).")
      .def_property_readonly("compliance", &DcMotor<double>::compliance)
      .def_property_readonly("motor_velocity_rad_per_s", &DcMotor<double>::motor_velocity_rad_per_s,
                             "ω_m: the rotor's speed on the output scale.")
      .def_property_readonly("twist_rad", &DcMotor<double>::twist_rad, "δ = θ_m/N − θ_l of a compliant drive.")
      .def("set_two_mass_state", &DcMotor<double>::set_two_mass_state, "motor_velocity_rad_per_s"_a, "twist_rad"_a)
      .def_property_readonly("contact_side", &DcMotor<double>::contact_side,
                             "Backlash: the side of the play in contact (+1, −1), 0 inside it.")
      .def_property_readonly("impacts", &DcMotor<double>::impacts)
      .def_property_readonly("impact_loss_j", &DcMotor<double>::impact_loss_j,
                             "Backlash: kinetic energy lost in the plastic impacts so far [J].");
}

void bind_motor(py::module_& m) {
  // ---------------------------------------------------------------- plant
  py::class_<MotorParameters<double>> parameters(m, "MotorParameters",
                                                 "Physical parameters of the motor (docs/model.md §1); defaults: "
                                                 "qube-servo-2, no attachment. Keyword arguments set fields.");
  parameters.def(py::init([](const py::kwargs& kw) {
        auto p = std::make_unique<MotorParameters<double>>();
        py::object self = py::cast(p.get(), py::return_value_policy::reference);
        for (auto item : kw) {
          const std::string key = py::str(item.first);
          if (!py::hasattr(self, key.c_str()) || key == "first_order_a_per_s" ||
              key == "first_order_b_rad_per_s2_per_v")
            throw py::type_error("MotorParameters has no field '" + key + "'");
          py::setattr(self, key.c_str(), item.second);
        }
        return p;
      }))
      .def_readwrite("resistance_ohm", &MotorParameters<double>::resistance_ohm)
      .def_readwrite("inductance_h", &MotorParameters<double>::inductance_h)
      .def_readwrite("torque_constant_nm_per_a", &MotorParameters<double>::torque_constant_nm_per_a)
      .def_readwrite("backemf_constant_v_s_per_rad", &MotorParameters<double>::backemf_constant_v_s_per_rad)
      .def_readwrite("inertia_kgm2", &MotorParameters<double>::inertia_kgm2)
      .def_readwrite("viscous_friction_nm_s_per_rad", &MotorParameters<double>::viscous_friction_nm_s_per_rad)
      .def_readwrite("coulomb_friction_nm", &MotorParameters<double>::coulomb_friction_nm)
      .def_readwrite("static_friction_nm", &MotorParameters<double>::static_friction_nm)
      .def_property(
          "friction_model",
          [](const MotorParameters<double>& p) { return std::string(enum_text(p.friction_model)); },
          [](MotorParameters<double>& p, const std::string& text) {
            p.friction_model = enum_argument<FrictionModel>("friction_model", text);
          },
          "\"stick-slip\" (default, exact) or \"smooth\" (τ_c·tanh(ω/ω_ε), RK4)")
      .def_readwrite("coulomb_smoothing_rad_per_s", &MotorParameters<double>::coulomb_smoothing_rad_per_s)
      .def_readwrite("load_torque_nm", &MotorParameters<double>::load_torque_nm)
      .def_readwrite("voltage_limit_v", &MotorParameters<double>::voltage_limit_v)
      .def_property_readonly("first_order_a_per_s", &MotorParameters<double>::first_order_a_per_s,
                             "A of Eq. 4 [1/s]")
      .def_property_readonly("first_order_b_rad_per_s2_per_v", &MotorParameters<double>::first_order_b_rad_per_s2_per_v,
                             "B of Eq. 4 [rad/s² per V]")
      .def("is_valid", &MotorParameters<double>::is_valid)
      .def("__repr__", [](const MotorParameters<double>& p) {
        return "MotorParameters(R=" + num(p.resistance_ohm) + ", L=" + num(p.inductance_h) + ", J=" +
               num(p.inertia_kgm2) + ", A=" + num(p.first_order_a_per_s()) +
               ", B=" + num(p.first_order_b_rad_per_s2_per_v()) + ")";
      });
  renamed_attribute(parameters, "first_order_b", "first_order_b_rad_per_s2_per_v");
  m.def("qube_servo_2",
        [](const std::string& attachment) {
          return qube_servo_2<double>(enum_argument<Attachment>("attachment", attachment));
        },
        "attachment"_a = "none", "The qube-servo-2 preset (docs/model.md §1) with attachment 'none' or 'disk'.");

  py::class_<MotorState<double>>(m, "MotorState", "θ [rad], ω [rad/s], i [A].")
      .def(py::init([](double a, double w, double i) { return MotorState<double>{a, w, i}; }),
           "angle_rad"_a = 0.0, "velocity_rad_per_s"_a = 0.0, "current_a"_a = 0.0)
      .def_readwrite("angle_rad", &MotorState<double>::angle_rad)
      .def_readwrite("velocity_rad_per_s", &MotorState<double>::velocity_rad_per_s)
      .def_readwrite("current_a", &MotorState<double>::current_a)
      .def("__repr__", [](const MotorState<double>& s) {
        return "MotorState(angle_rad=" + num(s.angle_rad) + ", velocity_rad_per_s=" + num(s.velocity_rad_per_s) +
               ", current_a=" + num(s.current_a) + ")";
      });
  py::class_<MotorEnergy<double>>(m, "MotorEnergy", "Energy integrals since reset [J].")
      .def_readonly("electrical_j", &MotorEnergy<double>::electrical_j)
      .def_readonly("resistive_j", &MotorEnergy<double>::resistive_j)
      .def_readonly("friction_j", &MotorEnergy<double>::friction_j)
      .def_readonly("load_j", &MotorEnergy<double>::load_j);

  py::class_<DcMotor<double>> motor(m, "DcMotor",
                              "The simulated motor (plant truth): L di/dt = v − R i − k_m ω, J dω/dt = k_t i − ..., "
                              "RK4 with `substeps` steps per period, or integrator=\"exact-zoh\": the exact "
                              "zero-order hold, split at the stick-slip friction's mode changes (docs/model.md §1).");
  motor
      .def(py::init([](const MotorParameters<double>& p, int substeps, const std::string& integrator) {
             require(check(p));
             if (substeps < 1) bad("substeps = " + std::to_string(substeps) + " (allowed: ≥ 1)");
             return DcMotor<double>(p, substeps, enum_argument<Integrator>("integrator", integrator));
           }),
           "parameters"_a = MotorParameters<double>{}, "substeps"_a = 10, "integrator"_a = "rk4")
      .def_property_readonly("uses_exact_zoh", &DcMotor<double>::uses_exact_zoh)
      .def("step", &DcMotor<double>::step, "voltage_v"_a, "period_s"_a,
           "Integrates one period with v held constant (zero-order hold).")
      .def("reset", &DcMotor<double>::reset, "state"_a = MotorState<double>{}, "Sets the state, zeroes the energies.")
      .def("set_parameters", &DcMotor<double>::set_parameters, "parameters"_a,
           "New parameters from now on (state continuous).")

      .def_property_readonly("last_step_current_limited", &DcMotor<double>::last_step_current_limited,
                             "True when the limit held the current during part of the last step.")
      .def_property_readonly("last_terminal_voltage_v", &DcMotor<double>::last_terminal_voltage_v,
                             "With a current limit: the mean over the last step of the voltage the driver applied.")
      .def("is_step_stable",
           [](const DcMotor<double>& d, double period_s) {
             return DcMotor<double>::is_step_stable(d.parameters(), period_s, d.substeps());
           },
           "period_s"_a)
      .def_property_readonly("state", &DcMotor<double>::state)
      .def_property_readonly("energy", &DcMotor<double>::energy)
      .def_property_readonly("parameters", &DcMotor<double>::parameters)
      .def_property_readonly("substeps", &DcMotor<double>::substeps)
      .def_property_readonly("angle_rad", [](const DcMotor<double>& d) { return d.state().angle_rad; })
      .def_property_readonly("velocity_rad_per_s", [](const DcMotor<double>& d) { return d.state().velocity_rad_per_s; })
      .def_property_readonly("current_a", [](const DcMotor<double>& d) { return d.state().current_a; })
      .def("stored_energy_j", &DcMotor<double>::stored_energy_j);
  bind_motor_drive(motor);

}

void bind_sensors(py::module_& m) {
  // ---------------------------------------------------------------- sensors
  py::class_<Measurement<double>>(m, "Measurement", "What a controller sees: θ_m [rad], ω_m [rad/s].")
      .def(py::init([](double a, double w) { return Measurement<double>{a, w}; }), "angle_rad"_a = 0.0,
           "velocity_rad_per_s"_a = 0.0)
      .def_readwrite("angle_rad", &Measurement<double>::angle_rad)
      .def_readwrite("velocity_rad_per_s", &Measurement<double>::velocity_rad_per_s)
      .def("__repr__", [](const Measurement<double>& s) {
        return "Measurement(angle_rad=" + num(s.angle_rad) + ", velocity_rad_per_s=" + num(s.velocity_rad_per_s) + ")";
      });

  py::class_<IdealSensor<double>>(m, "IdealSensor", "θ_m = θ, ω_m = ω exactly.")
      .def(py::init<>())
      .def("reset", &IdealSensor<double>::reset)
      .def("sample", [](IdealSensor<double>& s, const MotorState<double>& x, double ts) { return s.sample(x, ts); },
           "truth"_a, "period_s"_a = 1e-3)
      .def("sample", [](IdealSensor<double>& s, const DcMotor<double>& d, double ts) { return s.sample(d.state(), ts); },
           "motor"_a, "period_s"_a = 1e-3);

  py::class_<EncoderSensor<double>>(m, "EncoderSensor",
                                    "Quantised angle (2π/counts_per_rev) and the filtered derivative "
                                    "ω_c s/(s+ω_c) (Tustin) for the velocity; optional seeded angle noise.")
      .def(py::init([](int counts, double cutoff, double noise, std::uint64_t seed, const py::kwargs& other) {
             refuse_keywords("EncoderSensor", other, {{"cutoff_rad_per_s", "velocity_cutoff_rad_per_s"}});
             const EncoderParameters<double> p{counts, cutoff, noise, seed};
             require(check(p));
             return EncoderSensor<double>(p);
           }),
           "counts_per_rev"_a = kEncoder.counts_per_rev, "velocity_cutoff_rad_per_s"_a = kEncoder.velocity_cutoff_rad_per_s,
           "noise_std_rad"_a = kEncoder.noise_std_rad, "noise_seed"_a = kEncoder.noise_seed)
      .def("reset", &EncoderSensor<double>::reset)
      .def("sample", [](EncoderSensor<double>& s, const MotorState<double>& x, double ts) { return s.sample(x, ts); },
           "truth"_a, "period_s"_a = 1e-3)
      .def("sample", [](EncoderSensor<double>& s, const DcMotor<double>& d, double ts) { return s.sample(d.state(), ts); },
           "motor"_a, "period_s"_a = 1e-3)
      .def("quantise", &EncoderSensor<double>::quantise, "angle_rad"_a)
      .def_property_readonly("count_size_rad", &EncoderSensor<double>::count_size_rad);

}

void bind_references(py::module_& m) {
  // ---------------------------------------------------------------- references
  py::class_<ReferenceSample<double>>(m, "ReferenceSample", "θ_d [rad], ω_d [rad/s], ω̇_d [rad/s²] at one instant.")
      .def(py::init([](double a, double w, double dw) { return ReferenceSample<double>{a, w, dw}; }),
           "angle_rad"_a = 0.0, "velocity_rad_per_s"_a = 0.0, "acceleration_rad_per_s2"_a = 0.0)
      .def_readwrite("angle_rad", &ReferenceSample<double>::angle_rad)
      .def_readwrite("velocity_rad_per_s", &ReferenceSample<double>::velocity_rad_per_s)
      .def_readwrite("acceleration_rad_per_s2", &ReferenceSample<double>::acceleration_rad_per_s2)
      .def("__repr__", [](const ReferenceSample<double>& s) {
        return "ReferenceSample(angle_rad=" + num(s.angle_rad) + ", velocity_rad_per_s=" + num(s.velocity_rad_per_s) +
               ", acceleration_rad_per_s2=" + num(s.acceleration_rad_per_s2) + ")";
      });

  auto component = [](ReferenceKind kind, double start) {
    ReferenceComponent<double> c;
    c.type = kind;
    c.start_s = start;
    return c;
  };
  py::class_<Reference<double>>(m, "Reference",
                                "A sum of ramp/sine/step components with analytic derivatives (docs/model.md §3); "
                                "combine with +.")
      .def(py::init([](double offset) {
             Reference<double> r;
             r.set_offset_rad(offset);
             return r;
           }),
           "offset_rad"_a = 0.0, "A constant reference (offset only).")
      .def_static("ramp",
                  [component](double slope, double start) {
                    auto c = component(ReferenceKind::ramp, start);
                    c.slope_rad_per_s = slope;
                    require(check(c));
                    return Reference<double>(c);
                  },
                  "slope_rad_per_s"_a = kComponent.slope_rad_per_s, "start_s"_a = 0.0)
      .def_static("sine",
                  [component](double amplitude, double frequency, double phase, double start) {
                    auto c = component(ReferenceKind::sine, start);
                    c.amplitude_rad = amplitude;
                    c.frequency_hz = frequency;
                    c.phase_rad = phase;
                    require(check(c));
                    return Reference<double>(c);
                  },
                  "amplitude_rad"_a = kComponent.amplitude_rad, "frequency_hz"_a = kComponent.frequency_hz,
                  "phase_rad"_a = kComponent.phase_rad,
                  "start_s"_a = 0.0)
      .def_static("step",
                  [component](double amplitude, double rise_time, double start) {
                    auto c = component(ReferenceKind::step, start);
                    c.height_rad = amplitude;
                    c.rise_time_s = rise_time;
                    require(check(c));
                    return Reference<double>(c);
                  },
                  "amplitude_rad"_a = kComponent.height_rad, "rise_time_s"_a = kComponent.rise_time_s, "start_s"_a = 0.0)
      .def("__add__",
           [](const Reference<double>& a, const Reference<double>& b) {
             Reference<double> out = a;
             out.set_offset_rad(a.offset_rad() + b.offset_rad());
             for (int n = 0; n < b.size(); ++n)
               if (!out.add(b.component(n)))
                 bad("too many components (allowed: at most " + std::to_string(Reference<double>::kMaxComponents) + ")");
             return out;
           })
      .def("evaluate", &Reference<double>::evaluate, "t_s"_a)
      .def("__call__", &Reference<double>::evaluate, "t_s"_a)
      .def_property_readonly("offset_rad", &Reference<double>::offset_rad)
      .def_property_readonly("size", &Reference<double>::size);

}

void bind_voltage_limit(py::module_& m) {
  // ---------------------------------------------------------------- voltage limit
  py::class_<LimitedVoltage<double>>(m, "LimitedVoltage", "The applied voltage and what the limiter did.")
      .def_readonly("voltage_v", &LimitedVoltage<double>::voltage_v)
      .def_property_readonly("saturated", [](const LimitedVoltage<double>& v) -> bool { return v.saturated; })
      .def_property_readonly("non_finite_command",
                             [](const LimitedVoltage<double>& v) -> bool { return v.non_finite_command; })
      .def_property_readonly("bad_limit", [](const LimitedVoltage<double>& v) -> bool { return v.bad_limit; })
      .def("__float__", [](const LimitedVoltage<double>& v) { return v.voltage_v; })
      .def("__repr__", [](const LimitedVoltage<double>& v) {
        return "LimitedVoltage(voltage_v=" + num(v.voltage_v) + ", saturated=" + (v.saturated ? "True" : "False") + ")";
      });
  m.def("limit_voltage", &limit_voltage<double>, "command_v"_a, "limit_v"_a = 5.0,
        "v = clamp(v_cmd, ±V_max); a non-finite command gives 0 V and non_finite_command (docs/model.md §4).");
}

}  // namespace

void bind_plant(py::module_& m) {
  bind_compliance(m);
  bind_motor(m);
  bind_sensors(m);
  bind_references(m);
  bind_voltage_limit(m);
}

}  // namespace dcservo::python
