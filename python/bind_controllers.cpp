// python/bind_controllers.cpp — step-level RLS estimator and the PID, LQR and
// sliding mode controllers (double precision). Arguments are checked by the
// parameter structs' check() (parameter_fields.hpp), with the same ranges as
// the scenario keys; the sliding mode controller is built from the scenario
// keys themselves (the loader's schema), like dcservo.controller.
#include <array>
#include <limits>
#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_common.hpp"

#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo::python {
namespace {

using namespace pybind11::literals;
using Pair = std::array<double, 2>;
// Keyword defaults are the structs' member initialisers.
const RlsParameters<double> kRls{};
const PidParameters<double> kPid{};
const LqrWeights<double> kLqr{};

RlsParameters<double> rls_parameters(Pair forgetting, Pair initial_estimate, Pair initial_covariance,
                                     std::optional<Pair> covariance_max) {
  RlsParameters<double> p;
  p.forgetting = forgetting;
  p.initial_estimate = initial_estimate;
  p.initial_covariance = initial_covariance;
  p.covariance_max = covariance_max ? *covariance_max
                                    : Pair{std::max(1e4, initial_covariance[0]), std::max(1e8, initial_covariance[1])};
  require(check(p));
  return p;
}


template <typename C, typename Cls>
void bind_update(Cls& cls) {
  const char* doc =
      "One sample k: v_cmd(k) [V] from the measurement θ_m, ω_m, the reference at t_k, the voltage v(k−1)\n"
      "actually applied over the last period (0 at k = 0), Ts and the voltage limit V_max in force (+inf: none;\n"
      "PID's anti-windup reads it). Clamp the result yourself (limit_voltage).";
  auto fn = [](C& c, const dcservo::Measurement<double>& m, const dcservo::ReferenceSample<double>& r,
               double previous_voltage_v, double sample_time_s, double voltage_limit_v) {
    if (!(voltage_limit_v > 0.0)) bad("voltage_limit_v = " + num(voltage_limit_v) + " (allowed: number in (0, inf])");
    return c.update(dcservo::ControlInput<double>{m, r, previous_voltage_v, sample_time_s, voltage_limit_v});
  };
  const double none = std::numeric_limits<double>::infinity();
  cls.def("update", fn, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0, "sample_time_s"_a = 1e-3,
          "voltage_limit_v"_a = none, doc);
  cls.def("step", fn, "measurement"_a, "reference"_a, "previous_voltage_v"_a = 0.0, "sample_time_s"_a = 1e-3,
          "voltage_limit_v"_a = none, "Same as update.");
  cls.def("reset", &C::reset, "Back to the initial state (parameters kept).");
  static const std::string signals_doc = "Internal signals of the last update " + signals_dict_keys() + " (NaN: n/a).";
  cls.def("signals", [](const C& c) { return signals_dict(c.signals()); }, signals_doc.c_str());
  cls.def_property_readonly("e1_rad", [](const C& c) { return c.signals().e1_rad; }, "e₁ = θ_d − θ_m [rad]");
  cls.def_property_readonly("e2_rad_per_s", [](const C& c) { return c.signals().e2_rad_per_s; },
                            "e₂ = ω_d − ω_m [rad/s]");
  renamed_attribute(cls, "e1", "e1_rad");
  renamed_attribute(cls, "e2", "e2_rad_per_s");
}

/// RlsEstimator: the paper's estimator stepped on its own.
void bind_estimator(py::module_& m) {
  py::class_<RlsMultiForgetting<double>> rls(m, "RlsEstimator",
                                         "RLS with one forgetting factor per parameter (Eqs. 5–15, docs/model.md §5): "
                                         "θ̂ = [Â, B̂] of ω̇ + Aω = Bv.");
  rls.def(py::init([](Pair forgetting, Pair initial_estimate, Pair initial_covariance, std::optional<Pair> cov_max) {
             return RlsMultiForgetting<double>(rls_parameters(forgetting, initial_estimate, initial_covariance, cov_max));
           }),
           "forgetting"_a = kRls.forgetting, "initial_estimate"_a = kRls.initial_estimate,
           "initial_covariance"_a = kRls.initial_covariance, "covariance_max"_a = py::none())
      .def("update", &RlsMultiForgetting<double>::update, "velocity_rad_per_s"_a, "previous_voltage_v"_a,
           "sample_time_s"_a,
           "Sample k with ω_m(k), the applied v(k−1) and Ts (ω_m(k−1) is stored). False if skipped or first.")
      .def("update_regression", &RlsMultiForgetting<double>::update_regression, "phi"_a, "y"_a,
           "The Eq. 12–14 update for a regressor φ and output y.")
      .def("reset", &RlsMultiForgetting<double>::reset)
      .def_property_readonly("estimate",
                             [](const RlsMultiForgetting<double>& r) {
                               const auto e = r.estimate();
                               return py::make_tuple(e.a_hat_per_s, e.b_hat);
                             },
                             "(Â [1/s], B̂ [rad/s² per V])")
      .def_property_readonly("a_hat_per_s", [](const RlsMultiForgetting<double>& r) { return r.estimate().a_hat_per_s; },
                             "Â [1/s]")
      .def_property_readonly("b_hat", [](const RlsMultiForgetting<double>& r) { return r.estimate().b_hat; },
                             "B̂ [rad/s² per V]")
      .def_property_readonly("covariance", &RlsMultiForgetting<double>::covariance)
      .def_property_readonly("last_determinant", &RlsMultiForgetting<double>::last_determinant)
      .def_property_readonly("skipped_updates", &RlsMultiForgetting<double>::skipped_updates);
  renamed_attribute(rls, "a_hat", "a_hat_per_s");
}

/// PidController, LqrController and nominal_lqr_gain.
void bind_pid_lqr(py::module_& m) {
  py::class_<PidController<double>> pid(m, "PidController",
                                        "v = k_p e₁ + k_d e₂ + k_i ∫e₁ dt (Eq. 33); optional conditional-integration "
                                        "anti-windup at ±voltage_limit_v of each update.");
  pid.def(py::init([](double kp, double ki, double kd, bool anti_windup, std::optional<double> voltage_limit_v) {
            if (voltage_limit_v)
              bad("PidController takes no voltage_limit_v: anti-windup uses the limit in force at each sample, "
                  "update(..., voltage_limit_v=V)");
            const PidParameters<double> p{kp, ki, kd, anti_windup};
            require(check(p));
            return PidController<double>(p);
          }),
          "kp"_a = kPid.kp, "ki"_a = kPid.ki, "kd"_a = kPid.kd, "anti_windup"_a = kPid.anti_windup,
          "voltage_limit_v"_a = py::none())
      .def_property_readonly("integral", &PidController<double>::integral, "∫e₁ dt [rad·s]");
  bind_update<PidController<double>>(pid);

  py::class_<LqrController<double>> lqr(m, "LqrController",
                                        "v = −K e + (A_n ω_d + ω̇_d)/B_n on the nominal error model (docs/model.md §8). "
                                        "K from the Riccati equation for Q = diag(q), R = r_weight, or given.");
  lqr.def(py::init([](Pair q, double r_weight, std::optional<Pair> gain) {
            const LqrWeights<double> w{q, r_weight};
            require(check(w));
            LqrParameters<double> p = io::nominal_lqr(w, "LqrController");
            if (gain) p.gain = *gain;
            require(check(p));  // a given K finite (lqr_controller.hpp's relations)
            return LqrController<double>(p);
          }),
          "q"_a = kLqr.q, "r_weight"_a = kLqr.r_weight, "gain"_a = py::none())
      .def_property_readonly("gain", [](const LqrController<double>& c) { return c.parameters().gain; }, "K = [k₁, k₂]")
      .def_property_readonly("nominal_a_per_s", [](const LqrController<double>& c) { return c.parameters().nominal_a_per_s; })
      .def_property_readonly("nominal_b_rad_per_s2_per_v", [](const LqrController<double>& c) { return c.parameters().nominal_b; },
                             "B_n of the nominal model [rad/s² per V]");
  renamed_attribute(lqr, "nominal_b", "nominal_b_rad_per_s2_per_v");
  bind_update<LqrController<double>>(lqr);
  m.def("nominal_lqr_gain",
        [](Pair q, double r_weight, std::optional<MotorParameters<double>> plant) {
          const LqrWeights<double> w{q, r_weight};
          require(check(w));
          if (plant) return io::nominal_lqr(w, *plant, "nominal_lqr_gain").gain;
          return io::nominal_lqr(w, "nominal_lqr_gain").gain;
        },
        "q"_a = kLqr.q, "r_weight"_a = kLqr.r_weight, "plant"_a = py::none(),
        "K of docs/model.md §8 for the nominal plant `plant` (a MotorParameters, e.g. dcservo.plant(s)['nominal_parameters']; "
        "default: the qube-servo-2 without attachment).");
}

/// SlidingModeController, built from a [[controller]] table's keys.
void bind_sliding_mode(py::module_& m) {
  py::class_<SlidingModeController<double>> smc(
      m, "SlidingModeController",
      "σ = e₂ + c e₁, v = (c e₂ + ρ sign σ)/B̂ (Eq. 30) with live estimates; type 'smc-fixed' (ρ = rho) or "
      "'smc-adaptive' (ρ = max((1 + r)|ω̇_d + Â ω_m| + α/2, ρ_min), Table 1). Built from the keys of a sliding mode "
      "[[controller]] table, validated by the same schema; dcservo.controller(type='smc-…') gives the same object.");
  smc.def(py::init([](const py::args& args, const py::kwargs& keys) {
            if (!args.empty())
              bad("SlidingModeController takes keywords only, the keys of a [[controller]] table: "
                  "SlidingModeController(type=\"smc-adaptive\", c=20.0, estimator={\"forgetting\": [0.995, 0.995]})");
            const std::string text =
                py::module_::import("dcservo.steps").attr("_sliding_mode_toml")(keys).cast<std::string>();
            const io::Scenario sc = io::load_scenario_string(text, "<dcservo.SlidingModeController>");
            return SlidingModeController<double>(*sc.controllers.at(0).smc());
          }),
          "SlidingModeController(**keys): type ('smc-adaptive', the default, or 'smc-fixed'), c [1/s], rho, r, alpha, "
          "rho_min, reaching, reaching_time_s and estimator (a dict of [controller.estimator] keys: method, forgetting, "
          "initial_estimate, ..., b_min, b_max), as in docs/scenario-keys.md.")
      .def_property_readonly("type",
                             [](const SlidingModeController<double>& s) {
                               return std::string(s.parameters().mode == SwitchingGainMode::fixed ? "smc-fixed"
                                                                                                  : "smc-adaptive");
                             },
                             "'smc-fixed' or 'smc-adaptive', the [[controller]] type")
      .def_property_readonly("estimator_method",
                             [](const SlidingModeController<double>& s) {
                               return std::string(s.parameters().estimator.method == EstimatorMethod::robust ? "robust"
                                                                                                             : "paper");
                             },
                             "'paper' (Eqs. 5–15) or 'robust' (docs/robust-estimation.md)")
      .def_property_readonly("sigma", [](const SlidingModeController<double>& s) { return s.signals().sigma; },
                             "σ of the last update")
      .def_property_readonly("rho", [](const SlidingModeController<double>& s) { return s.signals().rho; },
                             "ρ of the last update [rad/s²]")
      .def_property_readonly("estimate",
                             [](const SlidingModeController<double>& s) {
                               const auto e = s.estimator().estimate();
                               return py::make_tuple(e.a_hat_per_s, e.b_hat);
                             },
                             "(Â [1/s], B̂ [rad/s² per V]) now (B̂ before projection)")
      .def_property_readonly("a_hat_per_s",
                             [](const SlidingModeController<double>& s) { return s.estimator().estimate().a_hat_per_s; },
                             "Â [1/s] now")
      .def_property_readonly("b_hat", [](const SlidingModeController<double>& s) { return s.estimator().estimate().b_hat; },
                             "B̂ [rad/s² per V] now (before projection)")
      .def_property_readonly("b_for_control",
                             [](const SlidingModeController<double>& s) { return s.estimator().b_for_control(); },
                             "B̂ projected to [b_min, b_max], the value the law divides by")
      .def_property_readonly("d_hat_rad_per_s2",
                             [](const SlidingModeController<double>& s) { return s.estimator().load_estimate(); },
                             "d̂ [rad/s²] of the robust estimator (0 for the paper's)")
      .def_property_readonly("robust_counters",
                             [](const SlidingModeController<double>& s) -> py::object {
                               const auto* robust = s.estimator().robust();
                               if (robust == nullptr) return py::none();
                               return to_python(io::robust_counters_json(robust->counters()));
                             },
                             "What the robust estimator did with its samples, under summary.json's keys (None: paper)")
      .def_property_readonly("covariance", [](const SlidingModeController<double>& s) { return s.estimator().covariance(); });
  renamed_attribute(smc, "mode", "type", "('smc-fixed' or 'smc-adaptive')");
  renamed_attribute(smc, "a_hat", "a_hat_per_s");
  renamed_attribute(smc, "load_estimate", "d_hat_rad_per_s2");
  bind_update<SlidingModeController<double>>(smc);
}

}  // namespace

void bind_controllers(py::module_& m) {
  bind_estimator(m);
  bind_pid_lqr(m);
  bind_sliding_mode(m);
}

}  // namespace dcservo::python
