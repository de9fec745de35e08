#include "dcservo/scenario/scenario_limits.hpp"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstring>
#include <sstream>

#include <sys/stat.h>

#include "dcservo/dc_motor.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/os/safe_text.hpp"
#include "scenario/table_reader.hpp"

namespace dcservo::io {

namespace {

std::atomic<std::uint64_t> g_max_samples{kDefaultMaxSamples};

std::string num(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

/// Largest |R(hλ)| over the eigenvalues λ of the ω–i block, R the RK4 amplification.
double rk4_spectral_radius(const MotorParameters<double>& p, double h) {
  // The smooth friction's slope at ω = 0 acts as viscous friction; stick-slip is linear in each mode.
  const double b = p.viscous_friction_nm_s_per_rad +
                   (p.friction_model == FrictionModel::smooth ? p.coulomb_friction_nm / p.coulomb_smoothing_rad_per_s : 0.0);
  const double a11 = -b / p.inertia_kgm2, a12 = p.torque_constant_nm_per_a / p.inertia_kgm2;
  const double a21 = -p.backemf_constant_v_s_per_rad / p.inductance_h, a22 = -p.resistance_ohm / p.inductance_h;
  const double half_trace = 0.5 * (a11 + a22);
  const double det = a11 * a22 - a12 * a21;
  const std::complex<double> root = std::sqrt(std::complex<double>(half_trace * half_trace - det, 0.0));
  double worst = 0.0;
  for (const std::complex<double> lambda : {half_trace + root, half_trace - root}) {
    const std::complex<double> z = h * lambda;
    const std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
    worst = std::max(worst, std::abs(r));
  }
  return worst;
}

bool rk4_stable(const MotorParameters<double>& p, double ts, long long substeps) {
  const double r = rk4_spectral_radius(p, ts / double(substeps));
  return r <= 1.0 + 1e-12;
}

/// Smallest substep count with a stable RK4 step (saturates at INT_MAX).
long long min_rk4_substeps(const MotorParameters<double>& p, double ts) {
  long long hi = 1;
  while (!rk4_stable(p, ts, hi) && hi < 2147483647LL) hi = std::min(2 * hi, 2147483647LL);
  if (!rk4_stable(p, ts, hi)) return 2147483647LL;
  long long lo = hi / 2;  // unstable (or 0)
  while (hi - lo > 1) {
    const long long mid = lo + (hi - lo) / 2;
    (rk4_stable(p, ts, mid) ? hi : lo) = mid;
  }
  return hi;
}

/// The plant set (initial, or after a change) in range (check(): every member, J and the derived
/// A, B of Eq. 4), and stable under the scenario's integrator and Ts.
void check_parameters(const Scenario& s, const MotorParameters<double>& m, const std::string& when) {
  auto fail = [&](const std::string& key, const std::string& problem) {
    throw ConfigError(s.source, 0, 0, key, problem + when);
  };
  if (const Violation v = check(m); !v.ok()) fail("plant", "plant." + std::string(v.key) + ": " + detail::violation_text(v));

  if (s.integrator == Integrator::exact_zoh && DcMotor<double>::is_piecewise_linear(m)) {
    if (!DcMotor<double>::exact_coefficients_finite(m, s.sample_time_s))
      fail("integrator", "the exact-zoh coefficients are not finite for these parameters");
    return;
  }
  if (!rk4_stable(m, s.sample_time_s, s.substeps)) {
    const double r = rk4_spectral_radius(m, s.sample_time_s / s.substeps);
    const long long need = min_rk4_substeps(m, s.sample_time_s);
    fail("substeps", "RK4 would be unstable: the discretised plant has an eigenvalue of modulus " + num(r) +
                         " > 1 at h = sample_time_s/substeps = " + num(s.sample_time_s / s.substeps) +
                         " s (allowed: substeps ≥ " + std::to_string(need) +
                         (DcMotor<double>::is_piecewise_linear(m) ? ", or integrator = \"exact-zoh\")" : ")"));
  }
}

}  // namespace

std::uint64_t max_samples() noexcept { return g_max_samples.load(); }
void set_max_samples(std::uint64_t n) noexcept { g_max_samples.store(n); }

void check_scenario_file(const std::string& path) { check_input_file(path, kScenarioInput); }

void check_scenario_limits(const Scenario& s) {
  const double n = s.duration_s / s.sample_time_s + 0.5;
  if (!(n >= 1.0))
    throw ConfigError(s.source, 0, 0, "duration_s", "gives no sample (duration_s/sample_time_s < 0.5)");
  const double total = std::floor(n) * double(s.controllers.size());
  const std::uint64_t limit = max_samples();
  if (!(total <= double(limit)))
    throw ConfigError(s.source, 0, 0, "duration_s",
                      "the run would record " + num(std::floor(n)) + " samples × " +
                          std::to_string(s.controllers.size()) + " controller(s) = " + num(total) +
                          " samples (allowed: at most " + std::to_string(limit) +
                          ", --max-samples; a sample is about 300 bytes of CSV on disk, 420 bytes of memory in Python)");
  check_parameters(s, s.motor, "");
  for (const auto& change : s.schedule) {
    if (!(change.at_s < s.duration_s))
      throw ConfigError(s.source, 0, 0, "plant.schedule.at_s",
                        "= " + num(change.at_s) + " is at or after the end (allowed: < duration_s = " +
                            num(s.duration_s) + ")");
    check_parameters(s, change.parameters, " (after the change at " + num(change.at_s) + " s)");
  }
}

std::optional<std::string> ControllerFileNames::add(const std::string& name, int line) {
  const std::string file = file_slug(name) + ".csv";
  if (file.size() > kMaxFileNameBytes)
    return "is " + std::to_string(name.size()) + " bytes long; its file name would exceed " +
           std::to_string(kMaxFileNameBytes) + " bytes (allowed: at most " + std::to_string(kMaxFileNameBytes - 4) +
           " file-name bytes)";
  const auto [it, inserted] = seen_.emplace(case_folded_file_name(file), std::make_pair(name, line));
  if (inserted) return std::nullopt;
  return "'" + safe_text(name) + "' (line " + std::to_string(line) + ") and '" + safe_text(it->second.first) +
         "' (line " + std::to_string(it->second.second) + ") would both write " + safe_text(file) +
         " (allowed: names that differ after mapping to file names: " + kFileNameRule + ")";
}

}  // namespace dcservo::io
