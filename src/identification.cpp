#include "dcservo/io/identification.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Dense>

#include "dcservo/io/text_table.hpp"

namespace dcservo::io {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
enum Index { kA, kB, kC, kD, kW0, kOffset, kParams };

/// (1 − e^{−A t})/A, → t as A → 0.
double phi(double a, double t) { return std::abs(a * t) < 1e-12 ? t : -std::expm1(-a * t) / a; }

/// One sample of the model with v held: exact, with zero crossings and sticking.
void advance(double a, double b, double c, double d, double v, double ts, double& w, double& theta) {
  double remaining = ts;
  const double drive = b * v - d;
  for (int pass = 0; pass < 3 && remaining > 0.0; ++pass) {
    double s = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
    if (s == 0.0) {
      if (std::abs(drive) <= c) return;  // sticks for the rest of the sample
      s = drive > 0.0 ? 1.0 : -1.0;
    }
    const double u = drive - c * s;
    // ω(t) = ω e^{−At} + u φ(A, t); θ(t) = θ + ∫ω = θ + ω φ(A,t) + u (t − φ(A,t))/A
    auto angle_gain = [&](double t) { return std::abs(a) < 1e-12 ? 0.5 * t * t : (t - phi(a, t)) / a; };
    if (s * u < 0.0 && w != 0.0) {
      // ω(t) = u/A + (ω − u/A) e^{−At} reaches 0 when e^{−At} = (u/A)/(u/A − ω).
      const double ratio = (u / a) / (u / a - w);
      if (ratio > 0.0 && ratio < 1.0) {
        const double tc = -std::log(ratio) / a;
        if (tc < remaining) {
          theta += w * phi(a, tc) + u * angle_gain(tc);
          w = 0.0;
          remaining -= tc;
          continue;
        }
      }
    }
    theta += w * phi(a, remaining) + u * angle_gain(remaining);
    w = w * std::exp(-a * remaining) + u * phi(a, remaining);
    return;
  }
}

using Params = Eigen::Matrix<double, kParams, 1>;

/// Simulates the model from t = 0; the voltage reaches the rotor `delay_s` late
/// (the armature's lag, docs/model.md §11: L/R ≪ Ts acts as a delay).
void simulate(const Params& p, const MotorLog& log, double delay_s, std::size_t n, std::vector<double>& theta,
              std::vector<double>* omega = nullptr) {
  theta.resize(n);
  if (omega) omega->resize(n);
  const double ts = log.sample_time_s;
  const double a = std::max(p[kA], 1e-9), c = std::max(p[kC], 0.0);
  const auto whole = std::size_t(delay_s / ts);
  const double frac = delay_s - double(whole) * ts;
  auto voltage = [&](std::size_t k, std::size_t back) { return k >= back ? log.voltage_v[k - back] : log.voltage_v[0]; };
  double w = p[kW0], th = log.angle_rad[0] + p[kOffset];
  for (std::size_t k = 0; k < n; ++k) {
    theta[k] = th;
    if (omega) (*omega)[k] = w;
    if (frac > 0.0) advance(a, p[kB], c, p[kD], voltage(k, whole + 1), frac, w, th);
    advance(a, p[kB], c, p[kD], voltage(k, whole), ts - frac, w, th);
  }
}

/// Second-order state variable filter λ²/(s+λ)², exact ZOH per sample: x = [F u, sF u].
struct Svf {
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
  double lambda;
  Svf(double l, double ts) : lambda(l) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    m(0, 1) = 1.0;
    m(1, 0) = -l * l;
    m(1, 1) = -2.0 * l;
    m(1, 2) = l * l;
    // e^{M ts} by scaling and squaring of a Taylor series (‖M ts‖ small after scaling).
    Eigen::Matrix3d x = m * ts;
    int squarings = 0;
    while (x.lpNorm<Eigen::Infinity>() > 0.1) {
      x /= 2.0;
      ++squarings;
    }
    Eigen::Matrix3d e = Eigen::Matrix3d::Identity(), term = Eigen::Matrix3d::Identity();
    for (int n = 1; n < 14; ++n) {
      term = term * x / double(n);
      e += term;
    }
    for (int s = 0; s < squarings; ++s) e = e * e;
    phi = e.topLeftCorner<2, 2>();
    gamma = e.topRightCorner<2, 1>();
  }
  /// Filtered signal: columns F u, sF u, s²F u.
  [[nodiscard]] Eigen::MatrixX3d run(const std::vector<double>& u) const {
    Eigen::MatrixX3d out(Eigen::Index(u.size()), 3);
    Eigen::Vector2d x(u.empty() ? 0.0 : u[0], 0.0);  // start at rest on the first value
    for (std::size_t k = 0; k < u.size(); ++k) {
      const auto i = Eigen::Index(k);
      out(i, 0) = x[0];
      out(i, 1) = x[1];
      out(i, 2) = lambda * lambda * (u[k] - x[0]) - 2.0 * lambda * x[1];
      x = phi * x + gamma * u[k];
    }
    return out;
  }
};

std::vector<double> zero_phase_velocity(const Svf& f, const std::vector<double>& theta, double /*ts*/) {
  const Eigen::MatrixX3d fwd = f.run(theta);
  std::vector<double> reversed(theta.rbegin(), theta.rend());
  const Eigen::MatrixX3d bwd = f.run(reversed);
  const std::size_t n = theta.size();
  std::vector<double> w(n);
  for (std::size_t k = 0; k < n; ++k) w[k] = 0.5 * (fwd(Eigen::Index(k), 1) - bwd(Eigen::Index(n - 1 - k), 1));
  return w;
}

int count_reversals(const std::vector<double>& w, std::size_t n, double threshold) {
  int reversals = 0, sign = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int s = w[k] > threshold ? 1 : (w[k] < -threshold ? -1 : 0);
    if (s != 0 && sign != 0 && s != sign) ++reversals;
    if (s != 0) sign = s;
  }
  return reversals;
}

}  // namespace

Identification identify(const MotorLog& log, const IdentificationOptions& options) {
  Identification id;
  const std::size_t n = log.size();
  const double ts = log.sample_time_s > 0.0 ? log.sample_time_s : (log.time_s[n - 1] - log.time_s[0]) / double(n - 1);
  MotorLog work = log;
  work.sample_time_s = ts;
  const auto n_fit = std::max<std::size_t>(kMinLogRows / 2, std::size_t(double(n) * (1.0 - options.holdout_fraction)));
  id.samples = n;
  id.fit_samples = n_fit;
  id.sample_time_s = ts;
  const double delay = std::max(options.electrical_time_constant_s, 0.0);
  id.electrical_time_constant_s = delay;

  // 1. Equation error on state-variable-filtered signals.
  const Svf svf(options.filter_bandwidth_rad_per_s, ts);
  const std::vector<double> w_hat = zero_phase_velocity(svf, work.angle_rad, ts);
  double w_scale = 0.0;
  for (std::size_t k = 0; k < n_fit; ++k) w_scale = std::max(w_scale, std::abs(w_hat[k]));
  id.reversals = count_reversals(w_hat, n_fit, 0.02 * w_scale);
  const bool reverses = id.reversals > 0;
  std::vector<double> sign_w(n), ones(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) sign_w[k] = w_hat[k] > 0.0 ? 1.0 : (w_hat[k] < 0.0 ? -1.0 : 0.0);
  const Eigen::MatrixX3d ft = svf.run(work.angle_rad), fv = svf.run(work.voltage_v), fs = svf.run(sign_w),
                         f1 = svf.run(ones);
  const auto skip = std::min<std::size_t>(n_fit / 4, std::size_t(8.0 / (options.filter_bandwidth_rad_per_s * ts)));
  const auto rows = Eigen::Index(n_fit - skip);
  Eigen::MatrixXd phi(rows, 4);
  Eigen::VectorXd y(rows);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::Index k = r + Eigen::Index(skip);
    y[r] = ft(k, 2);
    phi(r, 0) = -ft(k, 1);
    phi(r, 1) = fv(k, 0);
    phi(r, 2) = reverses ? -fs(k, 0) : 0.0;
    phi(r, 3) = -f1(k, 0);
  }
  Eigen::Vector4d ee = phi.colPivHouseholderQr().solve(y);
  if (!reverses) ee[2] = 0.0;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(ee[i])) ee[i] = 0.0;
  id.equation_error = {ee[0], ee[1], ee[2], ee[3]};

  // 2. Output error by Levenberg–Marquardt.
  Params p;
  p << std::max(ee[0], 0.1), ee[1], std::max(ee[2], 0.0), ee[3], w_hat[0], 0.0;
  const std::vector<int> free = reverses ? std::vector<int>{kA, kB, kC, kD, kW0, kOffset}
                                         : std::vector<int>{kA, kB, kD, kW0, kOffset};
  const auto m = Eigen::Index(free.size());
  std::vector<double> sim;
  auto residuals = [&](const Params& q, Eigen::VectorXd& r) {
    simulate(q, work, delay, n_fit, sim);
    r.resize(Eigen::Index(n_fit));
    for (std::size_t k = 0; k < n_fit; ++k) r[Eigen::Index(k)] = work.angle_rad[k] - sim[k];
    return r.squaredNorm();
  };
  auto jacobian = [&](const Params& q, Eigen::MatrixXd& jac) {
    jac.resize(Eigen::Index(n_fit), m);
    Eigen::VectorXd rp, rm;
    for (Eigen::Index j = 0; j < m; ++j) {
      const int i = free[std::size_t(j)];
      const double scale = i == kOffset ? 1e-3 : (i == kW0 ? 1.0 : std::max(std::abs(q[i]), 1.0));
      const double h = 1e-6 * scale;
      Params qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      residuals(qp, rp);
      residuals(qm, rm);
      jac.col(j) = -(rp - rm) / (2.0 * h);  // ∂θ_sim/∂p
    }
  };
  Eigen::VectorXd r;
  double cost = residuals(p, r);
  double mu = 1e-3;
  Eigen::MatrixXd jac;
  int it = 0;
  bool converged = false;
  for (; it < options.max_iterations && !converged; ++it) {
    jacobian(p, jac);
    const Eigen::MatrixXd h = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd damped = h;
      damped.diagonal() += mu * h.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = damped.ldlt().solve(g);
      Params q = p;
      for (Eigen::Index j = 0; j < m; ++j) q[free[std::size_t(j)]] += step[j];
      q[kA] = std::max(q[kA], 1e-6);
      q[kC] = std::max(q[kC], 0.0);
      Eigen::VectorXd rq;
      const double c2 = residuals(q, rq);
      if (std::isfinite(c2) && c2 < cost) {
        const double decrease = (cost - c2) / cost;
        p = q;
        r = rq;
        cost = c2;
        mu = std::max(mu / 3.0, 1e-9);
        improved = true;
        converged = decrease < 1e-10;
      } else {
        mu *= 4.0;
      }
    }
    if (!improved) converged = true;  // no step lowers the cost: at the minimum to rounding
  }
  id.iterations = it;
  residuals(p, r);
  jacobian(p, jac);

  // 3. Sandwich covariance with a Newey–West long-run score covariance.
  const auto nf = Eigen::Index(n_fit);
  const double mean_r = r.mean();
  const double var_r = (r.array() - mean_r).square().mean();
  int lags = 1;
  if (var_r > 0.0) {
    const int max_lag = int(std::min<std::size_t>(n_fit / 4, 2000));
    for (int l = 1; l <= max_lag; ++l) {
      const double rho = ((r.head(nf - l).array() - mean_r) * (r.tail(nf - l).array() - mean_r)).mean() / var_r;
      lags = l;
      if (rho < 0.05) break;
    }
  }
  const int bandwidth = std::min<int>(int(n_fit / 4), 4 * lags + 1);
  id.newey_west_lags = bandwidth;
  const Eigen::MatrixXd scores = jac.array().colwise() * r.array();  // row k: g_kᵀ
  Eigen::MatrixXd s = scores.transpose() * scores;
  for (int l = 1; l <= bandwidth; ++l) {
    const double weight = 1.0 - double(l) / double(bandwidth + 1);
    const Eigen::MatrixXd gamma = scores.topRows(nf - l).transpose() * scores.bottomRows(nf - l);
    s += weight * (gamma + gamma.transpose());
  }
  const Eigen::MatrixXd h = jac.transpose() * jac;
  const Eigen::MatrixXd h_inv = h.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::MatrixXd cov = h_inv * s * h_inv;
  auto column_of = [&](int i) -> Eigen::Index {
    for (Eigen::Index j = 0; j < m; ++j)
      if (free[std::size_t(j)] == i) return j;
    return -1;
  };
  // The fitted model is the motor's divided by κ = 1 − τ_e k_m B (the armature's
  // lag slows the response as extra inertia would): true = κ·fitted, κ = 1/(1 + τ_e k_m B').
  const double kappa = 1.0 / (1.0 + delay * options.backemf_constant_v_s_per_rad * p[kB]);
  id.inductance_scale = kappa;
  auto set = [&](IdentifiedValue& out, int i) {
    out.value = kappa * p[i];
    const Eigen::Index j = column_of(i);
    out.identified = j >= 0;
    // dB/dB' = κ²; the others scale by κ (their dependence on B' through κ is of order τ_e k_m B).
    out.ci95 = j >= 0 ? (i == kB ? kappa * kappa : kappa) * 1.96 * std::sqrt(std::max(cov(j, j), 0.0)) : kNaN;
  };
  set(id.a_per_s, kA);
  set(id.b_rad_per_s2_per_v, kB);
  set(id.coulomb_rad_per_s2, kC);
  set(id.load_rad_per_s2, kD);
  id.initial_velocity_rad_per_s = p[kW0];
  id.angle_offset_rad = p[kOffset];
  id.residual_rms_rad = std::sqrt(cost / double(n_fit));
  auto correlation = [&](int i1, int i2) {
    const Eigen::Index j1 = column_of(i1), j2 = column_of(i2);
    if (j1 < 0 || j2 < 0) return 0.0;
    return cov(j1, j2) / std::sqrt(cov(j1, j1) * cov(j2, j2));
  };
  if (!reverses)
    id.warnings.emplace_back(
        "the run never reverses: Coulomb friction and the load act alike, so C is fixed at 0 and d holds both");
  else if (std::abs(correlation(kC, kD)) > 0.99)
    id.warnings.emplace_back("not enough reversals to separate Coulomb friction C from the load d (|correlation| " +
                             general(std::abs(correlation(kC, kD)), 4) + ")");
  double w_mean = 0.0, w_sq = 0.0;
  for (std::size_t k = 0; k < n_fit; ++k) {
    w_mean += w_hat[k];
    w_sq += w_hat[k] * w_hat[k];
  }
  w_mean /= double(n_fit);
  const double w_std = std::sqrt(std::max(w_sq / double(n_fit) - w_mean * w_mean, 0.0));
  if (w_std < 0.05 * std::abs(w_mean))
    id.warnings.emplace_back("not enough excitation to separate A and B: the speed hardly changes (std " +
                             general(w_std, 4) + " rad/s about " + general(w_mean, 4) +
                             " rad/s), so the inertia cannot be told");
  else if (std::abs(correlation(kA, kB)) > 0.995)
    id.warnings.emplace_back("A and B are strongly correlated (|corr| = " + general(std::abs(correlation(kA, kB)), 4) +
                             "): the log fixes their ratio B/A (the steady speed per volt) better than either, so the "
                             "inertia is poorly determined; an excitation with faster speed changes separates them");
  for (auto [v, name] : {std::pair{&id.a_per_s, "A"}, std::pair{&id.b_rad_per_s2_per_v, "B"}})
    if (v->identified && !(v->ci95 < 0.2 * std::abs(v->value)))
      id.warnings.push_back(std::string(name) + " is poorly determined (95 % interval wider than ±20 %)");
  if (!converged)
    id.warnings.emplace_back("the output-error fit stopped at the iteration limit");

  // 4. Open-loop simulation of the whole log; fit on the held-out tail.
  std::vector<double> omega;
  simulate(p, work, delay, n, sim, &omega);
  double mean_tail = 0.0;
  for (std::size_t k = n_fit; k < n; ++k) mean_tail += work.angle_rad[k];
  mean_tail /= double(n - n_fit);
  double num = 0.0, den = 0.0;
  for (std::size_t k = n_fit; k < n; ++k) {
    num += std::pow(work.angle_rad[k] - sim[k], 2);
    den += std::pow(work.angle_rad[k] - mean_tail, 2);
  }
  id.fit_percent = den > 0.0 ? 100.0 * (1.0 - std::sqrt(num / den)) : kNaN;
  if (!(id.fit_percent >= 90.0))
    id.warnings.emplace_back("the model reproduces the held-out tail poorly (fit " + general(id.fit_percent, 4) +
                             " %): unmodelled dynamics or a changing plant");
  id.time_s = work.time_s;
  id.angle_rad = work.angle_rad;
  id.simulated_angle_rad = sim;
  id.simulated_velocity_rad_per_s = omega;
  id.filtered_velocity_rad_per_s = w_hat;
  return id;
}

MotorParameters<double> identified_motor(const Identification& id, const PlantConstants& k,
                                         std::vector<std::string>* warnings) {
  MotorParameters<double> m;
  m.resistance_ohm = k.resistance_ohm;
  m.inductance_h = k.inductance_h;
  m.torque_constant_nm_per_a = k.torque_constant_nm_per_a;
  m.backemf_constant_v_s_per_rad = k.backemf_constant_v_s_per_rad;
  m.voltage_limit_v = k.voltage_limit_v;
  const double b = id.b_rad_per_s2_per_v.value;
  m.inertia_kgm2 = k.torque_constant_nm_per_a / (b * k.resistance_ohm);
  const double viscous = id.a_per_s.value * m.inertia_kgm2 - k.torque_constant_nm_per_a * k.backemf_constant_v_s_per_rad / k.resistance_ohm;
  if (viscous < -0.02 * k.torque_constant_nm_per_a * k.backemf_constant_v_s_per_rad / k.resistance_ohm && warnings)
    warnings->push_back("A is below k_t·k_m/(J·R) for these motor constants (viscous friction " + general(viscous, 4) +
                        " N·m·s/rad): viscous_friction_nm_s_per_rad set to 0; check R, k_t, k_m");
  m.viscous_friction_nm_s_per_rad = std::max(viscous, 0.0);
  m.coulomb_friction_nm = std::max(id.coulomb_rad_per_s2.value, 0.0) * m.inertia_kgm2;
  m.load_torque_nm = id.load_rad_per_s2.value * m.inertia_kgm2;
  return m;
}

nlohmann::json identification_json(const Identification& id) {
  nlohmann::json j;
  auto put = [&](const char* key, const IdentifiedValue& v) {
    j[key] = v.value;
    j[std::string(key) + "_ci95"] = v.identified && std::isfinite(v.ci95) ? nlohmann::json(v.ci95) : nlohmann::json(nullptr);
  };
  put("a_per_s", id.a_per_s);
  put("b_rad_per_s2_per_v", id.b_rad_per_s2_per_v);
  put("coulomb_rad_per_s2", id.coulomb_rad_per_s2);
  put("load_rad_per_s2", id.load_rad_per_s2);
  j["fit_percent"] = std::isfinite(id.fit_percent) ? nlohmann::json(id.fit_percent) : nlohmann::json(nullptr);
  j["samples"] = id.samples;
  j["fit_samples"] = id.fit_samples;
  j["sample_time_s"] = id.sample_time_s;
  j["warnings"] = id.warnings;
  j["residual_rms_rad"] = id.residual_rms_rad;
  j["initial_velocity_rad_per_s"] = id.initial_velocity_rad_per_s;
  j["angle_offset_rad"] = id.angle_offset_rad;
  j["reversals"] = id.reversals;
  j["equation_error_start"] = {{"a_per_s", id.equation_error[0]},
                               {"b_rad_per_s2_per_v", id.equation_error[1]},
                               {"coulomb_rad_per_s2", id.equation_error[2]},
                               {"load_rad_per_s2", id.equation_error[3]}};
  j["inductance_scale"] = id.inductance_scale;
  j["electrical_time_constant_s"] = id.electrical_time_constant_s;
  j["method"] = {{"start", "equation error on state-variable-filtered signals"},
                 {"estimate", "output error (open-loop simulation), Levenberg-Marquardt"},
                 {"iterations", id.iterations},
                 {"interval", "sandwich covariance, Newey-West (Bartlett) score covariance"},
                 {"newey_west_lags", id.newey_west_lags}};
  return j;
}

std::string plant_toml(const MotorParameters<double>& m) {
  std::ostringstream s;
  s << std::setprecision(10);
  s << "# Identified by dcservo identify (docs/identify-and-tune.md): inertia from B, viscous friction\n"
       "# from A, Coulomb friction from C, load from d, with the motor constants R, k_t, k_m given.\n"
       "[plant]\n"
       "preset = \"qube-servo-2\"\n"
       "attachment = \"none\"\n"
    << "resistance_ohm = " << m.resistance_ohm << "\n"
    << "inductance_h = " << m.inductance_h << "\n"
    << "torque_constant_nm_per_a = " << m.torque_constant_nm_per_a << "\n"
    << "backemf_constant_v_s_per_rad = " << m.backemf_constant_v_s_per_rad << "\n"
    << "rotor_inertia_kgm2 = " << m.inertia_kgm2 << "   # the whole inertia J = k_t/(B R)\n"
    << "hub_mass_kg = 0.0\n"
    << "viscous_friction_nm_s_per_rad = " << m.viscous_friction_nm_s_per_rad << "\n"
    << "coulomb_friction_nm = " << m.coulomb_friction_nm << "\n"
    << "load_torque_nm = " << m.load_torque_nm << "\n"
    << "voltage_limit_v = " << m.voltage_limit_v << "\n";
  return s.str();
}

std::string fit_csv(const Identification& id) {
  std::ostringstream s;
  s << std::setprecision(12);
  s << "t_s,angle_rad,simulated_angle_rad,residual_rad,simulated_velocity_rad_per_s,filtered_velocity_rad_per_s\n";
  for (std::size_t k = 0; k < id.time_s.size(); ++k)
    s << id.time_s[k] << ',' << id.angle_rad[k] << ',' << id.simulated_angle_rad[k] << ','
      << id.angle_rad[k] - id.simulated_angle_rad[k] << ',' << id.simulated_velocity_rad_per_s[k] << ','
      << id.filtered_velocity_rad_per_s[k] << '\n';
  return s.str();
}

}  // namespace dcservo::io
