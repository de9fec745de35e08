// dcservo/metrics.hpp — figures of merit of a run (docs/model.md §9; the
// Figures struct and its list: figures.hpp), streamed sample by sample without storage.
//
//   rms_error_deg      = √(mean_k (θ_d(t_k) − θ(t_k))²)·180/π   (true θ)
//   max_abs_error_deg  = max_k |θ_d(t_k) − θ(t_k)|·180/π
//   energy_paper_j     = Σ_k v(k)(v(k) − k_m ω_m(k))/R · Ts      (Eq. 40, nominal R, k_m)
//   energy_electrical_j= ∫ v i dt of the simulated current (set by the loop)
//   mean_abs_voltage_v = mean_k |v(k)|;  chattering_v = Σ_k |v(k) − v(k−1)|
//   saturation_fraction= share of samples with |v_cmd| > V_max
//   estimates (SMC only): final and mean Â, B̂; errors |Â − A|/A, |B̂ − B|/B in %
//   against the A, B in force at each sample: mean over the run, final, and
//   estimate_error_*_pct = mean over the second half of the run (k ≥ N/2).
//   fault_count = samples with any fault flag.
// Preconditions: `add` called for k = 0 … N−1 in order with N given up front.
// Per sample the divisions are multiplications by reciprocals (1/R, and
// 100/|A|, 100/|B| recomputed only when the truth changes), so the figures
// agree with the formulas above to rounding (a few ulp).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "dcservo/figures.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {

class MetricsAccumulator {
 public:
  static constexpr double kDegPerRad = 57.29577951308232;

  MetricsAccumulator() = default;
  MetricsAccumulator(std::uint64_t total_samples, double nominal_resistance_ohm,
                     double nominal_backemf_v_s_per_rad) noexcept
      : total_(total_samples),
        km_nominal_(nominal_backemf_v_s_per_rad),
        inverse_r_nominal_(1.0 / nominal_resistance_ohm) {}

  /// Eq. 40 term of one sample, before multiplying by Ts.
  [[nodiscard]] double paper_power_w(double v, double measured_velocity) const noexcept {
    return v * (v - km_nominal_ * measured_velocity) * inverse_r_nominal_;
  }

  template <typename Scalar>
  DCSERVO_ALWAYS_INLINE void add(const SampleRecord<Scalar>& r, bool saturated, double sample_time_s) noexcept {
    const double err = double(r.theta_ref_rad) - double(r.theta_rad);
    sum_sq_error_ += err * err;
    max_abs_error_ = std::max(max_abs_error_, std::abs(err));
    const double v = double(r.voltage_v);
    sum_abs_v_ += std::abs(v);
    if (k_ > 0) chattering_ += std::abs(v - previous_v_);
    previous_v_ = v;
    if (saturated) ++saturated_;
    if (r.faults != kFaultNone) ++faults_;
    energy_paper_ += paper_power_w(v, double(r.omega_meas_rad_per_s)) * sample_time_s;
    const double a_hat = double(r.a_hat_per_s), b_hat = double(r.b_hat);
    if (std::isfinite(a_hat) || std::isfinite(b_hat)) {
      has_estimates_ = true;
      const double ea = error_a_.pct(a_hat, double(r.a_true_per_s));
      const double eb = error_b_.pct(b_hat, double(r.b_true));
      sum_a_ += a_hat; sum_b_ += b_hat; sum_ea_ += ea; sum_eb_ += eb;
      if (2 * k_ >= total_) { sum_ea_half_ += ea; sum_eb_half_ += eb; ++half_; }
      final_a_ = a_hat; final_b_ = b_hat; final_ea_ = ea; final_eb_ = eb;
    }
    ++k_;
  }
  void set_electrical_energy_j(double e) noexcept { energy_electrical_ = e; }
  /// Eq. 40 summed over the samples added so far [J] (the loop's running total).
  [[nodiscard]] double energy_paper_j() const noexcept { return energy_paper_; }

  [[nodiscard]] Figures figures() const noexcept {
    Figures f;
    const double n = k_ > 0 ? double(k_) : 1.0;
    f.samples = k_;
    f.rms_error_deg = std::sqrt(sum_sq_error_ / n) * kDegPerRad;
    f.max_abs_error_deg = max_abs_error_ * kDegPerRad;
    f.energy_paper_j = energy_paper_;
    f.energy_electrical_j = energy_electrical_;
    f.mean_abs_voltage_v = sum_abs_v_ / n;
    f.chattering_v = chattering_;
    f.saturation_fraction = double(saturated_) / n;
    f.fault_count = faults_;
    f.has_estimates = has_estimates_;
    if (has_estimates_) {
      f.final_a_hat_per_s = final_a_; f.final_b_hat = final_b_;
      f.mean_a_hat_per_s = sum_a_ / n; f.mean_b_hat = sum_b_ / n;
      f.final_a_error_pct = final_ea_; f.final_b_error_pct = final_eb_;
      f.mean_a_error_pct = sum_ea_ / n; f.mean_b_error_pct = sum_eb_ / n;
      const double h = half_ > 0 ? double(half_) : 1.0;
      f.estimate_error_a_pct = sum_ea_half_ / h; f.estimate_error_b_pct = sum_eb_half_ / h;
    }
    return f;
  }

 private:
  /// 100·|estimate − truth|/|truth|, with 100/|truth| kept until the truth changes.
  class RelativeErrorPct {
   public:
    double pct(double estimate, double truth) noexcept {
      if (truth != truth_) {  // also true for a NaN truth, which then gives NaN
        truth_ = truth;
        scale_ = 100.0 / std::abs(truth);
      }
      return std::abs(estimate - truth) * scale_;
    }

   private:
    double truth_ = std::numeric_limits<double>::quiet_NaN(), scale_ = 0.0;
  };
  std::uint64_t total_ = 0, k_ = 0, saturated_ = 0, faults_ = 0, half_ = 0;
  double km_nominal_ = 0.042, inverse_r_nominal_ = 1.0 / 8.4;
  RelativeErrorPct error_a_, error_b_;
  double sum_sq_error_ = 0, max_abs_error_ = 0, sum_abs_v_ = 0, chattering_ = 0, previous_v_ = 0;
  double energy_paper_ = 0, energy_electrical_ = 0;
  bool has_estimates_ = false;
  double sum_a_ = 0, sum_b_ = 0, sum_ea_ = 0, sum_eb_ = 0, sum_ea_half_ = 0, sum_eb_half_ = 0;
  double final_a_ = 0, final_b_ = 0, final_ea_ = 0, final_eb_ = 0;
};

}  // namespace dcservo
