// Friction benchmark (docs/performance.md, "Coulomb friction"): a PID sine
// run of an identified friction plant (the plant.toml `dcservo identify`
// writes for the lab motor of docs/identify-and-tune.md: no other key), timed
// in-process against the same plant with τ_c = 0, measured alternately back
// to back (the machine is shared, so each pair sees the same load), and the
// figures of the stick-slip run against a fine RK4 reference of the smooth
// model (ω_ε = 1e-4 rad/s).
// Usage: dcservo_friction_bench [duration_s = 1000] [pairs = 5]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

using namespace dcservo;
using namespace dcservo::io;

namespace {

// The identified plant (A ≈ 45 1/s, C ≈ 43 rad/s²: the small motor with Coulomb friction).
std::string scenario_text(double duration_s, const std::string& extra_plant) {
  return "name = \"identified friction plant, PID sine\"\nduration_s = " + std::to_string(duration_s) +
         "\n[plant]\npreset = \"qube-servo-2\"\nattachment = \"none\"\nresistance_ohm = 8.4\n"
         "inductance_h = 0.00116\ntorque_constant_nm_per_a = 0.042\nbackemf_constant_v_s_per_rad = 0.042\n"
         "rotor_inertia_kgm2 = 4.62e-06\nhub_mass_kg = 0.0\nviscous_friction_nm_s_per_rad = 0.0\n"
         "coulomb_friction_nm = 2.0e-4\nload_torque_nm = 0.0\nvoltage_limit_v = 5.0\n" +
         extra_plant + "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
}

double seconds_of(const Scenario& sc, Figures& figures) {
  const auto t0 = std::chrono::steady_clock::now();
  const ControllerResult r = run_controller<double>(sc, 0, false);
  const auto t1 = std::chrono::steady_clock::now();
  figures = r.figures;
  return std::chrono::duration<double>(t1 - t0).count();
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

}  // namespace

int main(int argc, char** argv) {
  const double duration = argc > 1 ? std::atof(argv[1]) : 1000.0;
  const int pairs = argc > 2 ? std::atoi(argv[2]) : 5;
  const Scenario friction = load_scenario_string(scenario_text(duration, ""), "friction");
  const Scenario linear = load_scenario_string(
      scenario_text(duration, "").replace(scenario_text(duration, "").find("coulomb_friction_nm = 2.0e-4"),
                                          std::string("coulomb_friction_nm = 2.0e-4").size(),
                                          "coulomb_friction_nm = 0.0"),
      "linear");
  std::printf("integrator: friction %s, linear %s\n", std::string(enum_text(friction.integrator)).c_str(),
              std::string(enum_text(linear.integrator)).c_str());
  std::vector<double> ratios, tf, tl;
  Figures ff, fl;
  for (int k = 0; k < pairs; ++k) {
    const double a = seconds_of(linear, fl);
    const double b = seconds_of(friction, ff);
    tl.push_back(a);
    tf.push_back(b);
    ratios.push_back(b / a);
    std::printf("pair %d: linear %.4f s, friction %.4f s, ratio %.3f\n", k, a, b, b / a);
  }
  std::sort(ratios.begin(), ratios.end());
  std::sort(tf.begin(), tf.end());
  std::sort(tl.begin(), tl.end());
  std::printf("median: linear %.4f s, friction %.4f s, ratio %.3f (min %.3f, max %.3f) over %d pairs of %.0f s runs\n",
              tl[tl.size() / 2], tf[tf.size() / 2], ratios[ratios.size() / 2], ratios.front(), ratios.back(), pairs,
              duration);

  // Reference: the smooth model, ω_ε = 1e-4 rad/s, RK4 with r·h = 0.1 (r = τ_c/(ω_ε J)), over the first 20 s.
  const double ref_duration = std::min(duration, 20.0);
  const Scenario exact = load_scenario_string(scenario_text(ref_duration, ""), "exact");
  Figures fe, fr;
  (void)seconds_of(exact, fe);
  const double omega_eps = 1e-4;
  MotorParameters<double> smooth = exact.motor;
  smooth.friction_model = FrictionModel::smooth;
  smooth.coulomb_smoothing_rad_per_s = omega_eps;
  const int substeps = int(std::ceil(smooth.stiffest_rate_per_s() * exact.sample_time_s / 0.1));
  const std::string ref_text = "substeps = " + std::to_string(substeps) + "\nintegrator = \"rk4\"\n" +
                               scenario_text(ref_duration, "friction_model = \"smooth\"\ncoulomb_smoothing_rad_per_s = 1e-4\n");
  const Scenario reference = load_scenario_string(ref_text, "reference");
  const double t_ref = seconds_of(reference, fr);
  std::printf("reference: smooth, omega_eps = %g rad/s, RK4, %d substeps (h = %.3g s, r·h = %.3f), %.0f s, took %.1f s\n",
              omega_eps, substeps, exact.sample_time_s / substeps,
              smooth.stiffest_rate_per_s() * exact.sample_time_s / substeps, ref_duration, t_ref);
  std::printf("figures (stick-slip exact vs reference): rms %.6f vs %.6f deg (%.4f %%), max %.6f vs %.6f deg (%.4f %%), "
              "energy %.6f vs %.6f J (%.4f %%)\n",
              fe.rms_error_deg, fr.rms_error_deg, 100 * rel(fe.rms_error_deg, fr.rms_error_deg), fe.max_abs_error_deg,
              fr.max_abs_error_deg, 100 * rel(fe.max_abs_error_deg, fr.max_abs_error_deg), fe.energy_electrical_j,
              fr.energy_electrical_j, 100 * rel(fe.energy_electrical_j, fr.energy_electrical_j));
  return 0;
}
