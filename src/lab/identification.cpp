#include "dcservo/lab/identification.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <sstream>

#include <Eigen/Dense>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/options/command_options.hpp"
#include "dcservo/run/text_table.hpp"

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
/// (the armature's lag, docs/model.md §11: L/R ≪ Ts acts as a delay). An even
/// log steps by its one sample time; an uneven one over each recorded
/// interval, the delayed voltage v(j) held over [t_j + delay, t_{j+1} + delay).
void simulate(const Params& p, const MotorLog& log, double delay_s, std::size_t n, std::vector<double>& theta,
              std::vector<double>* omega = nullptr) {
  theta.resize(n);
  if (omega) omega->resize(n);
  const double ts = log.sample_time_s;
  const double a = std::max(p[kA], 1e-9), c = std::max(p[kC], 0.0);
  double w = p[kW0], th = log.angle_rad[0] + p[kOffset];
  if (!log.even) {
    const std::vector<double>& t = log.time_s;
    std::size_t j = 0;  // the voltage in force: the last j with t_j + delay ≤ now (v(0) before)
    for (std::size_t k = 0; k < n; ++k) {
      theta[k] = th;
      if (omega) (*omega)[k] = w;
      if (k + 1 >= log.size()) break;
      double now = t[k];
      const double end = t[k + 1];
      while (now < end) {
        while (j + 1 < log.size() && t[j + 1] + delay_s <= now) ++j;
        const double until = j + 1 < log.size() ? std::min(end, t[j + 1] + delay_s) : end;
        const double v = t[j] + delay_s <= now ? log.voltage_v[j] : log.voltage_v[0];
        advance(a, p[kB], c, p[kD], v, until - now, w, th);
        now = until;
      }
    }
    return;
  }
  const auto whole = std::size_t(delay_s / ts);
  const double frac = delay_s - double(whole) * ts;
  auto voltage = [&](std::size_t k, std::size_t back) { return k >= back ? log.voltage_v[k - back] : log.voltage_v[0]; };
  for (std::size_t k = 0; k < n; ++k) {
    theta[k] = th;
    if (omega) (*omega)[k] = w;
    if (frac > 0.0) advance(a, p[kB], c, p[kD], voltage(k, whole + 1), frac, w, th);
    advance(a, p[kB], c, p[kD], voltage(k, whole), ts - frac, w, th);
  }
}

/// Second-order state variable filter λ²/(s+λ)², exact ZOH per sample: x = [F u, sF u].
/// Uneven logs: the exact ZOH of each interval, cached by interval length
/// (a board's log has few distinct steps).
struct Svf {
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
  double lambda;
  /// The log's intervals t_{k+1} − t_k (null: every step is the one of the constructor).
  const std::vector<double>* steps = nullptr;
  mutable std::map<double, std::pair<Eigen::Matrix2d, Eigen::Vector2d>> cache;

  static std::pair<Eigen::Matrix2d, Eigen::Vector2d> zoh(double l, double ts) {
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
    return {e.topLeftCorner<2, 2>(), e.topRightCorner<2, 1>()};
  }
  Svf(double l, double ts, const std::vector<double>* uneven_steps = nullptr) : lambda(l), steps(uneven_steps) {
    std::tie(phi, gamma) = zoh(l, ts);
  }
  const std::pair<Eigen::Matrix2d, Eigen::Vector2d>& interval(double dt) const {
    auto it = cache.find(dt);
    if (it == cache.end()) it = cache.emplace(dt, zoh(lambda, dt)).first;
    return it->second;
  }
  /// Filtered signal: columns F u, sF u, s²F u. `reversed`: u runs backwards in time
  /// (its interval m is steps[n − 2 − m]).
  [[nodiscard]] Eigen::MatrixX3d run(const std::vector<double>& u, bool reversed = false) const {
    Eigen::MatrixX3d out(Eigen::Index(u.size()), 3);
    Eigen::Vector2d x(u.empty() ? 0.0 : u[0], 0.0);  // start at rest on the first value
    for (std::size_t k = 0; k < u.size(); ++k) {
      const auto i = Eigen::Index(k);
      out(i, 0) = x[0];
      out(i, 1) = x[1];
      out(i, 2) = lambda * lambda * (u[k] - x[0]) - 2.0 * lambda * x[1];
      if (steps == nullptr || k + 1 >= u.size()) {
        x = phi * x + gamma * u[k];
      } else {
        const auto& [p, g] = interval((*steps)[reversed ? u.size() - 2 - k : k]);
        x = p * x + g * u[k];
      }
    }
    return out;
  }
};

std::vector<double> zero_phase_velocity(const Svf& f, const std::vector<double>& theta, double /*ts*/) {
  const Eigen::MatrixX3d fwd = f.run(theta);
  std::vector<double> reversed(theta.rbegin(), theta.rend());
  const Eigen::MatrixX3d bwd = f.run(reversed, true);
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

/// Step 1: equation error on state-variable-filtered signals (θ'' = −A θ' + B v − C sgn ω − d).
struct EquationError {
  std::vector<double> w_hat;  // zero-phase filtered velocity of the whole log
  int reversals = 0;          // in the fit part
  Eigen::Vector4d ee;         // A, B, C, d (C = 0 without reversals; non-finite → 0)
};
EquationError equation_error_fit(const MotorLog& work, std::size_t n_fit, double bandwidth_rad_per_s) {
  EquationError out;
  const std::size_t n = work.size();
  const double ts = work.sample_time_s;
  std::vector<double> steps;
  if (!work.even)
    for (std::size_t k = 1; k < n; ++k) steps.push_back(work.time_s[k] - work.time_s[k - 1]);
  const Svf svf(bandwidth_rad_per_s, ts, work.even ? nullptr : &steps);
  out.w_hat = zero_phase_velocity(svf, work.angle_rad, ts);
  const std::vector<double>& w_hat = out.w_hat;
  double w_scale = 0.0;
  for (std::size_t k = 0; k < n_fit; ++k) w_scale = std::max(w_scale, std::abs(w_hat[k]));
  out.reversals = count_reversals(w_hat, n_fit, 0.02 * w_scale);
  const bool reverses = out.reversals > 0;
  std::vector<double> sign_w(n), ones(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) sign_w[k] = w_hat[k] > 0.0 ? 1.0 : (w_hat[k] < 0.0 ? -1.0 : 0.0);
  const Eigen::MatrixX3d ft = svf.run(work.angle_rad), fv = svf.run(work.voltage_v), fs = svf.run(sign_w),
                         f1 = svf.run(ones);
  const auto skip = std::min<std::size_t>(n_fit / 4, std::size_t(8.0 / (bandwidth_rad_per_s * ts)));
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
  out.ee = phi.colPivHouseholderQr().solve(y);
  if (!reverses) out.ee[2] = 0.0;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(out.ee[i])) out.ee[i] = 0.0;
  return out;
}

/// The output error θ_log − θ_sim over the fit part, and its Jacobian ∂θ_sim/∂p in the free parameters
/// (central differences).
class OutputError {
 public:
  OutputError(const MotorLog& work, double delay_s, std::size_t n_fit, std::vector<int> free)
      : work_(work), delay_s_(delay_s), n_fit_(n_fit), free_(std::move(free)) {}
  [[nodiscard]] Eigen::Index free_count() const { return Eigen::Index(free_.size()); }
  [[nodiscard]] const std::vector<int>& free() const { return free_; }
  /// The free parameter i's column, or −1.
  [[nodiscard]] Eigen::Index column_of(int i) const {
    for (Eigen::Index j = 0; j < free_count(); ++j)
      if (free_[std::size_t(j)] == i) return j;
    return -1;
  }
  double residuals(const Params& q, Eigen::VectorXd& r) {
    simulate(q, work_, delay_s_, n_fit_, sim_);
    r.resize(Eigen::Index(n_fit_));
    for (std::size_t k = 0; k < n_fit_; ++k) r[Eigen::Index(k)] = work_.angle_rad[k] - sim_[k];
    return r.squaredNorm();
  }
  void jacobian(const Params& q, Eigen::MatrixXd& jac) {
    const Eigen::Index m = free_count();
    jac.resize(Eigen::Index(n_fit_), m);
    Eigen::VectorXd rp, rm;
    for (Eigen::Index j = 0; j < m; ++j) {
      const int i = free_[std::size_t(j)];
      const double scale = i == kOffset ? 1e-3 : (i == kW0 ? 1.0 : std::max(std::abs(q[i]), 1.0));
      const double h = 1e-6 * scale;
      Params qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      residuals(qp, rp);
      residuals(qm, rm);
      jac.col(j) = -(rp - rm) / (2.0 * h);  // ∂θ_sim/∂p
    }
  }

 private:
  const MotorLog& work_;
  double delay_s_;
  std::size_t n_fit_;
  std::vector<int> free_;
  std::vector<double> sim_;
};

/// Step 2: Levenberg–Marquardt from p. On return p, r, jac and cost are those of the minimum.
struct LmResult {
  int iterations = 0;
  bool converged = false;
  double cost = 0;
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
};
LmResult levenberg_marquardt(OutputError& oe, Params& p, int max_iterations) {
  LmResult out;
  const Eigen::Index m = oe.free_count();
  double cost = oe.residuals(p, out.r);
  double mu = 1e-3;
  int it = 0;
  bool converged = false;
  for (; it < max_iterations && !converged; ++it) {
    oe.jacobian(p, out.jac);
    const Eigen::MatrixXd h = out.jac.transpose() * out.jac;
    const Eigen::VectorXd g = out.jac.transpose() * out.r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd damped = h;
      damped.diagonal() += mu * h.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = damped.ldlt().solve(g);
      Params q = p;
      for (Eigen::Index j = 0; j < m; ++j) q[oe.free()[std::size_t(j)]] += step[j];
      q[kA] = std::max(q[kA], 1e-6);
      q[kC] = std::max(q[kC], 0.0);
      Eigen::VectorXd rq;
      const double c2 = oe.residuals(q, rq);
      if (std::isfinite(c2) && c2 < cost) {
        const double decrease = (cost - c2) / cost;
        p = q;
        out.r = rq;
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
  out.iterations = it;
  out.converged = converged;
  out.cost = cost;
  oe.residuals(p, out.r);
  oe.jacobian(p, out.jac);
  return out;
}

/// Step 3: sandwich covariance H⁻¹ S H⁻¹ of the free parameters, S the Newey–West long-run score
/// covariance with `bandwidth` lags (4 × the residuals' correlation length + 1, at most n/4).
Eigen::MatrixXd sandwich_covariance(const Eigen::VectorXd& r, const Eigen::MatrixXd& jac, int& bandwidth) {
  const Eigen::Index nf = r.size();
  const auto n_fit = std::size_t(nf);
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
  bandwidth = std::min<int>(int(n_fit / 4), 4 * lags + 1);
  const Eigen::MatrixXd scores = jac.array().colwise() * r.array();  // row k: g_kᵀ
  Eigen::MatrixXd s = scores.transpose() * scores;
  for (int l = 1; l <= bandwidth; ++l) {
    const double weight = 1.0 - double(l) / double(bandwidth + 1);
    const Eigen::MatrixXd gamma = scores.topRows(nf - l).transpose() * scores.bottomRows(nf - l);
    s += weight * (gamma + gamma.transpose());
  }
  const Eigen::Index m = jac.cols();
  const Eigen::MatrixXd h = jac.transpose() * jac;
  const Eigen::MatrixXd h_inv = h.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  return h_inv * s * h_inv;
}

/// A, B, C, d with their 95 % intervals, corrected for the armature's lag: the fitted model is the
/// motor's divided by κ = 1 − τ_e k_m B (the lag slows the response as extra inertia would):
/// true = κ·fitted, κ = 1/(1 + τ_e k_m B').
void report_parameters(Identification& id, const Params& p, const Eigen::MatrixXd& cov, const OutputError& oe,
                       double delay_s, double backemf_constant_v_s_per_rad) {
  const double kappa = 1.0 / (1.0 + delay_s * backemf_constant_v_s_per_rad * p[kB]);
  id.inductance_scale = kappa;
  auto set = [&](IdentifiedValue& out, int i) {
    out.value = kappa * p[i];
    const Eigen::Index j = oe.column_of(i);
    out.identified = j >= 0;
    // dB/dB' = κ²; the others scale by κ (their dependence on B' through κ is of order τ_e k_m B).
    const double variance = j >= 0 ? cov(j, j) : kNaN;
    // A variance that is not positive (a singular or indefinite sandwich) gives no interval: degenerate.
    out.degenerate = j >= 0 && !(variance > 0.0 && std::isfinite(variance));
    out.ci95 = j >= 0 && !out.degenerate ? (i == kB ? kappa * kappa : kappa) * 1.96 * std::sqrt(variance) : kNaN;
  };
  set(id.a_per_s, kA);
  set(id.b_rad_per_s2_per_v, kB);
  set(id.coulomb_rad_per_s2, kC);
  set(id.load_rad_per_s2, kD);
  id.initial_velocity_rad_per_s = p[kW0];
  id.angle_offset_rad = p[kOffset];
}

/// Non-finite estimates are refused (LogError): no plant.toml with inf or nan.
void check_finite(const Identification& id) {
  std::string bad;
  for (auto [v, name] : {std::pair{&id.a_per_s, "A"}, std::pair{&id.b_rad_per_s2_per_v, "B"},
                         std::pair{&id.coulomb_rad_per_s2, "C"}, std::pair{&id.load_rad_per_s2, "d"}})
    if (!std::isfinite(v->value)) bad += std::string(bad.empty() ? "" : ", ") + name + " = " + general(v->value);
  if (!std::isfinite(id.initial_velocity_rad_per_s) || !std::isfinite(id.angle_offset_rad))
    bad += std::string(bad.empty() ? "" : ", ") + "the initial state";
  if (!bad.empty())
    throw LogError("the fit gives non-finite estimates (" + bad +
                   "): the log's angles or voltages are beyond the range the fit can use; nothing identified");
}

/// What the log cannot tell apart: C from d without reversals, A from B without speed changes, wide
/// intervals, a fit stopped at the iteration limit.
void identifiability_warnings(Identification& id, const Eigen::MatrixXd& cov, const OutputError& oe,
                              const std::vector<double>& w_hat, std::size_t n_fit, bool reverses, bool converged) {
  auto correlation = [&](int i1, int i2) {
    const Eigen::Index j1 = oe.column_of(i1), j2 = oe.column_of(i2);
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
  for (auto [v, name] : {std::pair{&id.a_per_s, "A"}, std::pair{&id.b_rad_per_s2_per_v, "B"},
                         std::pair{&id.coulomb_rad_per_s2, "C"}, std::pair{&id.load_rad_per_s2, "d"}})
    if (v->degenerate)
      id.warnings.push_back(std::string(name) + ": the 95 % interval is degenerate (the fit's covariance gives it zero "
                                                "or negative width): the log does not tell its uncertainty");
  for (auto [v, name] : {std::pair{&id.a_per_s, "A"}, std::pair{&id.b_rad_per_s2_per_v, "B"}})
    if (v->identified && !v->degenerate && !(v->ci95 < 0.2 * std::abs(v->value)))
      id.warnings.push_back(std::string(name) + " is poorly determined (95 % interval wider than ±20 %)");
  if (!converged)
    id.warnings.emplace_back("the output-error fit stopped at the iteration limit");
}

/// Step 4: open-loop simulation of the whole log, the fit on the held-out tail, and the series.
void simulate_whole_log(Identification& id, const Params& p, const MotorLog& work, double delay_s,
                        std::size_t n_fit, const std::vector<double>& w_hat) {
  const std::size_t n = work.size();
  std::vector<double> sim, omega;
  simulate(p, work, delay_s, n, sim, &omega);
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
}

}  // namespace

Identification identify(const MotorLog& log, const IdentificationOptions& options) {
  require_options(options, "identify", Spelling::python);  // the edges check first, in their own spelling
  Identification id;
  const std::size_t n = log.size();
  const double ts = log.sample_time_s > 0.0 ? log.sample_time_s : (log.time_s[n - 1] - log.time_s[0]) / double(n - 1);
  MotorLog work = log;
  measure_time_steps(work);
  work.sample_time_s = ts;
  id.step_min_s = work.step_min_s;
  id.step_max_s = work.step_max_s;
  id.step_median_s = work.step_median_s;
  id.even_steps = work.even;
  if (!work.even)
    id.warnings.push_back("uneven time steps " + general(work.step_min_s * 1e3, 4) + "–" +
                          general(work.step_max_s * 1e3, 4) + " ms (median " + general(work.step_median_s * 1e3, 4) +
                          " ms): the model is integrated over each recorded interval");
  const auto n_fit = std::max<std::size_t>(kMinLogRows / 2, std::size_t(double(n) * (1.0 - options.holdout_fraction)));
  id.samples = n;
  id.fit_samples = n_fit;
  id.sample_time_s = ts;
  const double delay = std::max(options.electrical_time_constant_s, 0.0);
  id.electrical_time_constant_s = delay;

  const EquationError eq = equation_error_fit(work, n_fit, options.filter_bandwidth_rad_per_s);
  id.reversals = eq.reversals;
  const bool reverses = id.reversals > 0;
  const Eigen::Vector4d& ee = eq.ee;
  id.equation_error = {ee[0], ee[1], ee[2], ee[3]};

  Params p;
  p << std::max(ee[0], 0.1), ee[1], std::max(ee[2], 0.0), ee[3], eq.w_hat[0], 0.0;
  OutputError oe(work, delay, n_fit,
                 reverses ? std::vector<int>{kA, kB, kC, kD, kW0, kOffset} : std::vector<int>{kA, kB, kD, kW0, kOffset});
  const LmResult lm = levenberg_marquardt(oe, p, options.max_iterations);
  id.iterations = lm.iterations;

  int bandwidth = 0;
  const Eigen::MatrixXd cov = sandwich_covariance(lm.r, lm.jac, bandwidth);
  id.newey_west_lags = bandwidth;
  report_parameters(id, p, cov, oe, delay, options.backemf_constant_v_s_per_rad);
  id.residual_rms_rad = std::sqrt(lm.cost / double(n_fit));
  identifiability_warnings(id, cov, oe, eq.w_hat, n_fit, reverses, lm.converged);
  check_finite(id);
  simulate_whole_log(id, p, work, delay, n_fit, eq.w_hat);
  return id;
}

MotorParameters<double> identified_motor(const Identification& id, const PlantConstants& k,
                                         std::vector<std::string>* warnings) {
  MotorParameters<double> m;
  const double kt = k.output_torque_constant(), km = k.output_backemf_constant();
  m.resistance_ohm = k.resistance_ohm;
  m.inductance_h = k.inductance_h;
  m.torque_constant_nm_per_a = kt;
  m.backemf_constant_v_s_per_rad = km;
  m.voltage_limit_v = k.voltage_limit_v;
  const double b = id.b_rad_per_s2_per_v.value;
  m.inertia_kgm2 = kt / (b * k.resistance_ohm);
  const double viscous = id.a_per_s.value * m.inertia_kgm2 - kt * km / k.resistance_ohm;
  if (viscous < -0.02 * kt * km / k.resistance_ohm && warnings)
    warnings->push_back("A is below k_t·k_m/(J·R) for these motor constants (viscous friction " + general(viscous, 4) +
                        " N·m·s/rad): viscous_friction_nm_s_per_rad set to 0; check R, k_t, k_m");
  m.viscous_friction_nm_s_per_rad = std::max(viscous, 0.0);
  m.coulomb_friction_nm = std::max(id.coulomb_rad_per_s2.value, 0.0) * m.inertia_kgm2;
  m.load_torque_nm = id.load_rad_per_s2.value * m.inertia_kgm2;
  if (!(std::isfinite(m.inertia_kgm2) && m.inertia_kgm2 > 0.0 && std::isfinite(m.viscous_friction_nm_s_per_rad) &&
        std::isfinite(m.coulomb_friction_nm) && std::isfinite(m.load_torque_nm)))
    throw LogError("B = " + general(b) + " gives the inertia J = k_t/(B·R) = " + general(m.inertia_kgm2) +
                   " kg·m², not finite and positive: the log does not determine the motor (did it move?); "
                   "no plant.toml");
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
  j["time_step"] = {{"even", id.even_steps},
                    {"min_s", id.step_min_s},
                    {"median_s", id.step_median_s},
                    {"max_s", id.step_max_s},
                    {"jitter_s", id.step_max_s - id.step_min_s}};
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
    << "friction_model = \"stick-slip\"   # C·sign(ω), stuck while |B v − d| ≤ C: static friction = Coulomb\n"
    << "load_torque_nm = " << m.load_torque_nm << "\n"
    << "voltage_limit_v = " << m.voltage_limit_v << "\n";
  return s.str();
}

std::string plant_toml(const MotorParameters<double>& m, const PlantConstants& k) {
  const Drivetrain<double>& g = k.drivetrain;
  if (g.direct() && k.preset == "qube-servo-2") return plant_toml(m);
  // Motor side from k; the identified output-side J, b, τ_c, load split as the header says.
  const double reflect = g.gear_efficiency * g.gear_ratio * g.gear_ratio;  // η_g N²
  double rotor = k.rotor_inertia_kgm2;
  double output = m.inertia_kgm2 - reflect * rotor;
  if (!(rotor > 0.0) || !(output >= 0.0)) {
    rotor = m.inertia_kgm2 / reflect;
    output = 0.0;
  }
  std::ostringstream s;
  s << std::setprecision(10);
  s << "# Identified by dcservo identify (docs/identify-and-tune.md): the output shaft's inertia from B,\n"
       "# viscous friction from A, Coulomb friction from C, load from d, with the motor constants and the\n"
       "# gear of the motor identified (R, k_t, k_m, N, efficiencies).\n"
       "[plant]\n"
    << "preset = \"" << k.preset << "\"\n"
    << "attachment = \"none\"\n"
    << "resistance_ohm = " << k.resistance_ohm << "\n"
    << "inductance_h = " << k.inductance_h << "\n"
    << "torque_constant_nm_per_a = " << k.torque_constant_nm_per_a << "\n"
    << "backemf_constant_v_s_per_rad = " << k.backemf_constant_v_s_per_rad << "\n"
    << "rotor_inertia_kgm2 = " << rotor << "   # motor side J_m\n"
    << "hub_mass_kg = 0.0\n"
    << "added_inertia_kgm2 = 0.0\n"
    << "viscous_friction_nm_s_per_rad = 0.0\n"
    << "coulomb_friction_nm = 0.0\n"
    << "gear_ratio = " << g.gear_ratio << "\n"
    << "gear_efficiency = " << g.gear_efficiency << "\n"
    << "motor_efficiency = " << g.motor_efficiency << "\n"
    << "output_inertia_kgm2 = " << output << "   # J_eq = η_g N² J_m + this = k_t'/(B R) = " << m.inertia_kgm2 << "\n"
    << "output_viscous_friction_nm_s_per_rad = " << m.viscous_friction_nm_s_per_rad << "\n"
    << "output_coulomb_friction_nm = " << m.coulomb_friction_nm << "\n"
    << "load_torque_nm = " << m.load_torque_nm << "\n"
    << "voltage_limit_v = " << m.voltage_limit_v << "\n";
  return s.str();
}

PlantConstants plant_constants(const Scenario& sc) {
  PlantConstants k;
  k.resistance_ohm = sc.motor_side.resistance_ohm;
  k.inductance_h = sc.motor_side.inductance_h;
  k.torque_constant_nm_per_a = sc.motor_side.torque_constant_nm_per_a;
  k.backemf_constant_v_s_per_rad = sc.motor_side.backemf_constant_v_s_per_rad;
  k.voltage_limit_v = sc.motor.voltage_limit_v;
  k.preset = std::string(enum_text(sc.preset));
  k.drivetrain = sc.drivetrain;
  k.rotor_inertia_kgm2 = sc.inertia.rotor_inertia_kgm2;
  return k;
}

PlantConstants plant_constants_from_json(const nlohmann::json& j, int* counts_per_rev) {
  PlantConstants k;
  auto number = [&](const char* key, double& to) {
    if (!j.contains(key) || !j[key].is_number()) throw std::runtime_error(std::string("missing number '") + key + "'");
    to = j[key].get<double>();
  };
  number("resistance_ohm", k.resistance_ohm);
  number("inductance_h", k.inductance_h);
  number("torque_constant_nm_per_a", k.torque_constant_nm_per_a);
  number("backemf_constant_v_s_per_rad", k.backemf_constant_v_s_per_rad);
  number("voltage_limit_v", k.voltage_limit_v);
  number("rotor_inertia_kgm2", k.rotor_inertia_kgm2);
  number("gear_ratio", k.drivetrain.gear_ratio);
  number("gear_efficiency", k.drivetrain.gear_efficiency);
  number("motor_efficiency", k.drivetrain.motor_efficiency);
  if (j.contains("preset") && j["preset"].is_string()) k.preset = j["preset"].get<std::string>();
  if (counts_per_rev && j.contains("counts_per_output_rev") && j["counts_per_output_rev"].is_number_integer())
    *counts_per_rev = j["counts_per_output_rev"].get<int>();
  return k;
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
