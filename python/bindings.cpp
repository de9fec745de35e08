// dcservo._dcservo — pybind11 bindings of the numeric core (double) and the
// scenario runner. The Python package (python/dcservo/__init__.py) wraps the
// runner in dcservo.run; the step-level classes are used as they are.
//
// Every run goes through the same C++ as the CLI (load_scenario_*,
// run_scenario, controller_json), so the figures are identical to
// summary.json's. dcservo::io::ConfigError becomes dcservo.errors.ConfigError
// (a ValueError) with the same message and its file/line/column/key parts.
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/io/config_error.hpp"
#include "dcservo/io/paper.hpp"
#include "dcservo/io/provenance.hpp"
#include "dcservo/io/results_writer.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/simulation.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/sample_record.hpp"
#include "dcservo/sliding_mode.hpp"
#include "dcservo/voltage_limiter.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

using Pair = std::array<double, 2>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- JSON → Python
py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {  // a figure that is not a number: None, as null in summary.json
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(to_python(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    default: return py::none();
  }
}

py::array_t<double> to_array(const std::vector<double>& v) {
  py::array_t<double> a(py::ssize_t(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
  return a;
}

py::dict result_to_python(const dcservo::io::ScenarioResult& r) {
  py::list controllers;
  for (const auto& c : r.controllers) {
    py::dict signals;
    for (std::size_t n = 0; n < dcservo::kSignalNames.size(); ++n)
      signals[py::str(std::string(dcservo::kSignalNames[n]))] = to_array(c.trace.columns[n]);
    controllers.append(py::dict("summary"_a = to_python(dcservo::io::controller_json(c)), "signals"_a = signals));
  }
  return py::dict("scenario"_a = to_python(dcservo::io::scenario_json(r.scenario)), "controllers"_a = controllers, "provenance"_a = to_python(dcservo::io::provenance_json(r)));
}

// Runs without the GIL; every kPollSamples samples the poll takes the GIL and
// runs Python's signal handlers, so Ctrl-C stops the run with KeyboardInterrupt.
dcservo::io::ScenarioResult run_loaded(const dcservo::io::Scenario& sc) {
  struct Stop {};
  try {
    py::gil_scoped_release release;
    return dcservo::io::run_scenario(sc, true, [] {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw Stop{};
    });
  } catch (const Stop&) {
    throw py::error_already_set();  // the exception the signal handler raised
  }
}

// ---------------------------------------------------------------- validation helpers
[[noreturn]] void bad(const std::string& what) { throw py::value_error(what); }
std::string num(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

dcservo::RlsParameters<double> rls_parameters(Pair forgetting, Pair initial_estimate, Pair initial_covariance,
                                              std::optional<Pair> covariance_max) {
  dcservo::RlsParameters<double> p;
  p.forgetting = forgetting;
  p.initial_estimate = initial_estimate;
  p.initial_covariance = initial_covariance;
  p.covariance_max = covariance_max ? *covariance_max
                                    : Pair{std::max(1e4, initial_covariance[0]), std::max(1e8, initial_covariance[1])};
  for (int n = 0; n < 2; ++n) {
    if (!(forgetting[n] > 0 && forgetting[n] <= 1))
      bad("forgetting[" + std::to_string(n) + "] = " + num(forgetting[n]) + " (allowed: (0, 1])");
    if (!std::isfinite(initial_estimate[n])) bad("initial_estimate must be finite");
    if (!(initial_covariance[n] > 0) || !std::isfinite(initial_covariance[n]))
      bad("initial_covariance[" + std::to_string(n) + "] = " + num(initial_covariance[n]) + " (allowed: (0, inf))");
    if (!(p.covariance_max[n] >= initial_covariance[n]))
      bad("covariance_max[" + std::to_string(n) + "] = " + num(p.covariance_max[n]) +
          " must be ≥ initial_covariance = " + num(initial_covariance[n]));
  }
  return p;
}

template <typename C>
py::dict signals_dict(const C& c) {
  const auto& s = c.signals();
  return py::dict("e1_rad"_a = s.angle_error_rad, "e2_rad_per_s"_a = s.velocity_error_rad_per_s,
                  "sigma"_a = s.sliding_variable, "rho"_a = s.switching_gain, "a_hat_per_s"_a = s.estimate_a_per_s,
                  "b_hat"_a = s.estimate_b);
}

template <typename C, typename Cls>
void bind_update(Cls& cls) {
  const char* doc =
      "One sample k: v_cmd(k) [V] from the measurement θ_m, ω_m, the reference at t_k, the voltage v(k−1)\n"
      "actually applied over the last period (0 at k = 0) and Ts. Clamp the result yourself (limit_voltage).";
  auto fn = [](C& c, const dcservo::Measurement<double>& m, const dcservo::ReferenceSample<double>& r,
               double previous_voltage_v, double sample_time_s) {
    return c.update(dcservo::ControlInput<double>{m, r, previous_voltage_v, sample_time_s});
  };
  cls.def("update", fn, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0, "sample_time_s"_a = 1e-3, doc);
  cls.def("step", fn, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0, "sample_time_s"_a = 1e-3,
          "Same as update.");
  cls.def("reset", &C::reset, "Back to the initial state (parameters kept).");
  cls.def("signals", [](const C& c) { return signals_dict(c); },
          "Internal signals of the last update {e1_rad, e2_rad_per_s, sigma, rho, a_hat_per_s, b_hat} (NaN: n/a).");
  cls.def_property_readonly("e1", [](const C& c) { return c.signals().angle_error_rad; }, "e₁ = θ_d − θ_m [rad]");
  cls.def_property_readonly("e2", [](const C& c) { return c.signals().velocity_error_rad_per_s; },
                            "e₂ = ω_d − ω_m [rad/s]");
}

}  // namespace

PYBIND11_MODULE(_dcservo, m) {
  using namespace dcservo;
  m.doc() = "dcservo compiled core (double precision): plant, sensors, RLS, controllers, scenario runner";
  m.attr("version") = DCSERVO_VERSION;
  dcservo::python::bind_cli(m);
  dcservo::python::bind_sweep(m);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::ConfigError& e) {
      py::object cls = py::module_::import("dcservo.errors").attr("ConfigError");
      py::object exc = cls(e.what(), e.file(), e.line(), e.column(), e.key(), e.problem());
      PyErr_SetObject(cls.ptr(), exc.ptr());
    }
  });

  py::tuple names(kSignalNames.size());
  for (std::size_t n = 0; n < kSignalNames.size(); ++n) names[n] = py::str(std::string(kSignalNames[n]));
  m.attr("SIGNAL_NAMES") = names;
  python::bind_identify(m);

  // ---------------------------------------------------------------- runner
  m.def("_run_file", [](const std::string& path) { return result_to_python(run_loaded(io::load_scenario_file(path))); },
        "path"_a);
  m.def("_run_string",
        [](const std::string& text, const std::string& source) {
          return result_to_python(run_loaded(io::load_scenario_string(text, source)));
        },
        "text"_a, "source"_a);
  m.def("_check_file", [](const std::string& path) { return to_python(io::scenario_json(io::load_scenario_file(path))); },
        "path"_a);
  m.def("_check_string",
        [](const std::string& text, const std::string& source) {
          return to_python(io::scenario_json(io::load_scenario_string(text, source)));
        },
        "text"_a, "source"_a);
  m.def("_run_to_dir",
        [](const std::string& path, const std::string& out_dir) {
          const io::Scenario sc = io::load_scenario_file(path);
          io::OutputDirectory out(out_dir);  // refuses (locked, not ours, not writable) before the work
          const io::ScenarioResult result = run_loaded(sc);
          io::write_scenario_result(out, result);
          out.commit();
          return result_to_python(result);
        },
        "path"_a, "out"_a, "`dcservo run FILE --out DIR`: runs and writes summary.json and the CSVs.");
  m.def("_paper",
        [](const std::string& out, std::optional<double> duration_s, bool plots, bool html, const std::string& python) {
          io::PaperOptions o;
          o.out = out;
          o.duration_s = duration_s;
          o.plots = plots;
          o.html = html;
          o.python = python;
          io::PaperReport r;
          {
            py::gil_scoped_release release;
            r = io::run_paper(o);
          }
          return py::dict("summary"_a = to_python(r.summary), "tables_markdown"_a = r.tables_markdown);
        },
        "out"_a, "duration_s"_a = py::none(), "plots"_a = true, "html"_a = true, "python"_a = "/usr/bin/python3",
        "`dcservo paper`: every case, profile and controller; writes the folder (plots through `python`).");

  // ---------------------------------------------------------------- plant
  py::class_<MotorParameters<double>>(m, "MotorParameters",
                                      "Physical parameters of the motor (docs/model.md §1); defaults: qube-servo-2, "
                                      "no attachment. Keyword arguments set fields.")
      .def(py::init([](const py::kwargs& kw) {
        auto p = std::make_unique<MotorParameters<double>>();
        py::object self = py::cast(p.get(), py::return_value_policy::reference);
        for (auto item : kw) {
          const std::string key = py::str(item.first);
          if (!py::hasattr(self, key.c_str()) || key == "first_order_a_per_s" || key == "first_order_b")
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
      .def_readwrite("coulomb_smoothing_rad_per_s", &MotorParameters<double>::coulomb_smoothing_rad_per_s)
      .def_readwrite("load_torque_nm", &MotorParameters<double>::load_torque_nm)
      .def_readwrite("voltage_limit_v", &MotorParameters<double>::voltage_limit_v)
      .def_property_readonly("first_order_a_per_s", &MotorParameters<double>::first_order_a_per_s,
                             "A of Eq. 4 [1/s]")
      .def_property_readonly("first_order_b", &MotorParameters<double>::first_order_b_rad_per_s2_per_v,
                             "B of Eq. 4 [rad/s² per V]")
      .def("is_valid", &MotorParameters<double>::is_valid)
      .def("__repr__", [](const MotorParameters<double>& p) {
        return "MotorParameters(R=" + num(p.resistance_ohm) + ", L=" + num(p.inductance_h) + ", J=" +
               num(p.inertia_kgm2) + ", A=" + num(p.first_order_a_per_s()) +
               ", B=" + num(p.first_order_b_rad_per_s2_per_v()) + ")";
      });
  m.def("qube_servo_2",
        [](const std::string& attachment) {
          if (attachment != "none" && attachment != "disk")
            bad("attachment '" + attachment + "' (allowed: none, disk)");
          return qube_servo_2<double>(attachment == "disk" ? Attachment::disk : Attachment::none);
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

  py::class_<DcMotor<double>>(m, "DcMotor",
                              "The simulated motor (plant truth): L di/dt = v − R i − k_m ω, J dω/dt = k_t i − ..., "
                              "RK4 with `substeps` steps per period.")
      .def(py::init([](const MotorParameters<double>& p, int substeps) {
             if (!p.is_valid()) bad("invalid motor parameters (R, L, k_t, k_m, J, ω_ε, V_max > 0; b, τ_c ≥ 0)");
             if (substeps < 1) bad("substeps = " + std::to_string(substeps) + " (allowed: ≥ 1)");
             return DcMotor<double>(p, substeps);
           }),
           "parameters"_a = MotorParameters<double>{}, "substeps"_a = 10)
      .def("step", &DcMotor<double>::step, "voltage_v"_a, "period_s"_a,
           "Integrates one period with v held constant (zero-order hold).")
      .def("reset", &DcMotor<double>::reset, "state"_a = MotorState<double>{}, "Sets the state, zeroes the energies.")
      .def("set_parameters", &DcMotor<double>::set_parameters, "parameters"_a,
           "New parameters from now on (state continuous).")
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
      .def(py::init([](int counts, double cutoff, double noise, std::uint64_t seed) {
             if (counts < 1) bad("counts_per_rev = " + std::to_string(counts) + " (allowed: ≥ 1)");
             if (!(cutoff > 0) || !std::isfinite(cutoff)) bad("cutoff_rad_per_s = " + num(cutoff) + " (allowed: (0, inf))");
             if (!(noise >= 0) || !std::isfinite(noise)) bad("noise_std_rad = " + num(noise) + " (allowed: [0, inf))");
             return EncoderSensor<double>(EncoderParameters<double>{counts, cutoff, noise, seed});
           }),
           "counts_per_rev"_a = 2048, "cutoff_rad_per_s"_a = 50.0, "noise_std_rad"_a = 0.0, "noise_seed"_a = 1)
      .def("reset", &EncoderSensor<double>::reset)
      .def("sample", [](EncoderSensor<double>& s, const MotorState<double>& x, double ts) { return s.sample(x, ts); },
           "truth"_a, "period_s"_a = 1e-3)
      .def("sample", [](EncoderSensor<double>& s, const DcMotor<double>& d, double ts) { return s.sample(d.state(), ts); },
           "motor"_a, "period_s"_a = 1e-3)
      .def("quantise", &EncoderSensor<double>::quantise, "angle_rad"_a)
      .def_property_readonly("count_size_rad", &EncoderSensor<double>::count_size_rad);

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
    c.kind = kind;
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
                    return Reference<double>(c);
                  },
                  "slope_rad_per_s"_a = 1.5707963267948966, "start_s"_a = 0.0)
      .def_static("sine",
                  [component](double amplitude, double frequency, double phase, double start) {
                    if (!(frequency >= 0)) bad("frequency_hz = " + num(frequency) + " (allowed: [0, inf))");
                    auto c = component(ReferenceKind::sine, start);
                    c.amplitude_rad = amplitude;
                    c.frequency_hz = frequency;
                    c.phase_rad = phase;
                    return Reference<double>(c);
                  },
                  "amplitude_rad"_a = 1.5707963267948966, "frequency_hz"_a = 0.5, "phase_rad"_a = 0.0,
                  "start_s"_a = 0.0)
      .def_static("step",
                  [component](double amplitude, double rise_time, double start) {
                    if (!(rise_time >= 0)) bad("rise_time_s = " + num(rise_time) + " (allowed: [0, inf))");
                    auto c = component(ReferenceKind::step, start);
                    c.amplitude_rad = amplitude;
                    c.rise_time_s = rise_time;
                    return Reference<double>(c);
                  },
                  "amplitude_rad"_a = 1.5707963267948966, "rise_time_s"_a = 0.0, "start_s"_a = 0.0)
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

  // ---------------------------------------------------------------- estimator
  py::class_<RlsMultiForgetting<double>>(m, "RlsEstimator",
                                         "RLS with one forgetting factor per parameter (Eqs. 5–15, docs/model.md §5): "
                                         "θ̂ = [Â, B̂] of ω̇ + Aω = Bv.")
      .def(py::init([](Pair forgetting, Pair initial_estimate, Pair initial_covariance, std::optional<Pair> cov_max) {
             return RlsMultiForgetting<double>(rls_parameters(forgetting, initial_estimate, initial_covariance, cov_max));
           }),
           "forgetting"_a = Pair{0.995, 0.995}, "initial_estimate"_a = Pair{1.0, 100.0},
           "initial_covariance"_a = Pair{1e4, 1e8}, "covariance_max"_a = py::none())
      .def("update", &RlsMultiForgetting<double>::update, "velocity_rad_per_s"_a, "previous_voltage_v"_a,
           "sample_time_s"_a,
           "Sample k with ω_m(k), the applied v(k−1) and Ts (ω_m(k−1) is stored). False if skipped or first.")
      .def("update_regression", &RlsMultiForgetting<double>::update_regression, "phi"_a, "y"_a,
           "The Eq. 12–14 update for a regressor φ and output y.")
      .def("reset", &RlsMultiForgetting<double>::reset)
      .def_property_readonly("estimate",
                             [](const RlsMultiForgetting<double>& r) {
                               const auto e = r.estimate();
                               return py::make_tuple(e.a_per_s, e.b);
                             },
                             "(Â [1/s], B̂ [rad/s² per V])")
      .def_property_readonly("a_hat", [](const RlsMultiForgetting<double>& r) { return r.estimate().a_per_s; })
      .def_property_readonly("b_hat", [](const RlsMultiForgetting<double>& r) { return r.estimate().b; })
      .def_property_readonly("covariance", &RlsMultiForgetting<double>::covariance)
      .def_property_readonly("last_determinant", &RlsMultiForgetting<double>::last_determinant)
      .def_property_readonly("skipped_updates", &RlsMultiForgetting<double>::skipped_updates);

  // ---------------------------------------------------------------- controllers
  py::class_<PidController<double>> pid(m, "PidController",
                                        "v = k_p e₁ + k_d e₂ + k_i ∫e₁ dt (Eq. 33); optional conditional-integration "
                                        "anti-windup at ±voltage_limit_v.");
  pid.def(py::init([](double kp, double ki, double kd, bool anti_windup, double limit) {
            if (!std::isfinite(kp) || !std::isfinite(ki) || !std::isfinite(kd))
              bad("gains must be finite (kp = " + num(kp) + ", ki = " + num(ki) + ", kd = " + num(kd) + ")");
            if (anti_windup && !(limit > 0)) bad("voltage_limit_v = " + num(limit) + " (allowed: (0, inf))");
            return PidController<double>(PidParameters<double>{kp, ki, kd, anti_windup, limit});
          }),
          "kp"_a = 5.5, "ki"_a = 10.0, "kd"_a = 0.25, "anti_windup"_a = false, "voltage_limit_v"_a = 5.0)
      .def_property_readonly("integral", &PidController<double>::integral, "∫e₁ dt [rad·s]");
  bind_update<PidController<double>>(pid);

  py::class_<LqrController<double>> lqr(m, "LqrController",
                                        "v = −K e + (A_n ω_d + ω̇_d)/B_n on the nominal error model (docs/model.md §8). "
                                        "K from the Riccati equation for Q = diag(q), R = r_weight, or given.");
  lqr.def(py::init([](Pair q, double r_weight, std::optional<Pair> gain) {
            if (!(q[0] >= 0 && q[1] >= 0)) bad("q must be ≥ 0");
            if (!(r_weight > 0)) bad("r_weight = " + num(r_weight) + " (allowed: (0, inf))");
            LqrParameters<double> p = io::nominal_lqr(q, r_weight, "LqrController");
            if (gain) p.gain = *gain;
            return LqrController<double>(p);
          }),
          "q"_a = Pair{1000.0, 1.0}, "r_weight"_a = 1.0, "gain"_a = py::none())
      .def_property_readonly("gain", [](const LqrController<double>& c) { return c.parameters().gain; }, "K = [k₁, k₂]")
      .def_property_readonly("nominal_a_per_s", [](const LqrController<double>& c) { return c.parameters().nominal_a_per_s; })
      .def_property_readonly("nominal_b", [](const LqrController<double>& c) { return c.parameters().nominal_b; });
  bind_update<LqrController<double>>(lqr);
  m.def("nominal_lqr_gain",
        [](Pair q, double r_weight) { return io::nominal_lqr(q, r_weight, "nominal_lqr_gain").gain; },
        "q"_a = Pair{1000.0, 1.0}, "r_weight"_a = 1.0, "K of docs/model.md §8 for the nominal plant.");

  py::class_<SlidingModeController<double>> smc(
      m, "SlidingModeController",
      "σ = e₂ + c e₁, v = (c e₂ + ρ sign σ)/B̂ (Eq. 30) with live RLS estimates; mode 'fixed' (ρ = rho) or "
      "'adaptive' (ρ = max((1 + r)|ω̇_d + Â ω_m| + α/2, ρ_min), Table 1).");
  smc.def(py::init([](const std::string& mode, double c, double rho, double r, double alpha, double rho_min,
                      Pair forgetting, Pair initial_estimate, Pair initial_covariance, std::optional<Pair> cov_max,
                      double b_min, double b_max) {
            if (mode != "fixed" && mode != "adaptive") bad("mode '" + mode + "' (allowed: fixed, adaptive)");
            if (!(c > 0) || !std::isfinite(c)) bad("c = " + num(c) + " (allowed: (0, inf))");
            if (!(rho >= 0)) bad("rho = " + num(rho) + " (allowed: [0, inf))");
            if (!(r >= 0) || !(alpha >= 0) || !(rho_min >= 0))
              bad("r, alpha, rho_min must be ≥ 0 (r = " + num(r) + ", alpha = " + num(alpha) + ", rho_min = " +
                  num(rho_min) + ")");
            if (!(b_min > 0)) bad("b_min = " + num(b_min) + " (allowed: (0, inf))");
            if (!(b_max >= b_min)) bad("b_max = " + num(b_max) + " must be ≥ b_min = " + num(b_min));
            SlidingModeParameters<double> p;
            p.mode = mode == "fixed" ? SwitchingGainMode::fixed : SwitchingGainMode::adaptive;
            p.c = c;
            p.rho = rho;
            p.self_tuning = {r, alpha, rho_min};
            p.estimator.rls = rls_parameters(forgetting, initial_estimate, initial_covariance, cov_max);
            p.estimator.b_min = b_min;
            p.estimator.b_max = b_max;
            return SlidingModeController<double>(p);
          }),
          "mode"_a = "adaptive", "c"_a = 20.0, "rho"_a = 200.0, "r"_a = 0.5, "alpha"_a = 20.0, "rho_min"_a = 20.0,
          "forgetting"_a = Pair{0.995, 0.995}, "initial_estimate"_a = Pair{1.0, 100.0},
          "initial_covariance"_a = Pair{1e4, 1e8}, "covariance_max"_a = py::none(), "b_min"_a = 1.0,
          "b_max"_a = kInf)
      .def_property_readonly("mode",
                             [](const SlidingModeController<double>& s) {
                               return s.parameters().mode == SwitchingGainMode::fixed ? "fixed" : "adaptive";
                             })
      .def_property_readonly("sigma", [](const SlidingModeController<double>& s) { return s.signals().sliding_variable; },
                             "σ of the last update")
      .def_property_readonly("rho", [](const SlidingModeController<double>& s) { return s.signals().switching_gain; },
                             "ρ of the last update [rad/s²]")
      .def_property_readonly("estimate",
                             [](const SlidingModeController<double>& s) {
                               const auto e = s.estimator().estimate();
                               return py::make_tuple(e.a_per_s, e.b);
                             },
                             "(Â, B̂) now (B̂ before projection)")
      .def_property_readonly("a_hat", [](const SlidingModeController<double>& s) { return s.estimator().estimate().a_per_s; })
      .def_property_readonly("b_hat", [](const SlidingModeController<double>& s) { return s.estimator().estimate().b; })
      .def_property_readonly("b_for_control",
                             [](const SlidingModeController<double>& s) { return s.estimator().b_for_control(); },
                             "B̂ projected to [b_min, b_max], the value the law divides by")
      .def_property_readonly("covariance", [](const SlidingModeController<double>& s) { return s.estimator().covariance(); });
  bind_update<SlidingModeController<double>>(smc);

  // ---------------------------------------------------------------- voltage limit
  py::class_<LimitedVoltage<double>>(m, "LimitedVoltage", "The applied voltage and what the limiter did.")
      .def_readonly("voltage_v", &LimitedVoltage<double>::voltage_v)
      .def_readonly("saturated", &LimitedVoltage<double>::saturated)
      .def_readonly("non_finite_command", &LimitedVoltage<double>::non_finite_command)
      .def_readonly("bad_limit", &LimitedVoltage<double>::bad_limit)
      .def("__float__", [](const LimitedVoltage<double>& v) { return v.voltage_v; })
      .def("__repr__", [](const LimitedVoltage<double>& v) {
        return "LimitedVoltage(voltage_v=" + num(v.voltage_v) + ", saturated=" + (v.saturated ? "True" : "False") + ")";
      });
  m.def("limit_voltage", &limit_voltage<double>, "command_v"_a, "limit_v"_a = 5.0,
        "v = clamp(v_cmd, ±V_max); a non-finite command gives 0 V and non_finite_command (docs/model.md §4).");
  dcservo::python::bind_notebook(m);
}
