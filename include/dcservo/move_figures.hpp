// dcservo/move_figures.hpp — step-response figures per move segment
// (docs/model.md §9, "Figures per move"), streamed sample by sample.
//
// Segment n runs over [start, end) and moves from θ_from to θ_target (d = θ_target − θ_from),
// the reference at rest at the target from `arrive` on (the dwell). With the
// true angle θ(t_k) and t measured from the segment's start (python-control's
// step_info definitions, with the move's start value in place of 0):
//   rise_time_s       t(first θ reaching θ_from + 0.9 d) − t(first reaching θ_from + 0.1 d)
//   settling_time_s   t of the sample after the last one with |θ − θ_target| > band·|d|
//                     (band = settling_band_fraction); NaN (null) when the
//                     segment's last sample is outside the band
//   overshoot_pct     100·max(0, max_k sign(d)(θ − θ_target))/|d|
//   steady_state_error_rad  mean |θ_target − θ| over the second half of the dwell
//   energy_paper_j    Eq. 40 over the segment's samples; energy_electrical_j ∫ v i dt over them
//   peak_voltage_v, peak_current_a  max |v(k)|, max |i(k)| over the segment
// Rise, settling and overshoot are NaN for a segment with d = 0 (no move).
// Inputs: the segments (caller-owned rows, in time order), each record of
// the run in order. noexcept, no heap.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "dcservo/motion_profile.hpp"
#include "dcservo/sample_record.hpp"

namespace dcservo {

struct MoveFigures {
  SegmentTiming timing{};
  double rise_time_s = std::numeric_limits<double>::quiet_NaN();
  double settling_time_s = std::numeric_limits<double>::quiet_NaN();
  double overshoot_pct = std::numeric_limits<double>::quiet_NaN();
  double steady_state_error_rad = std::numeric_limits<double>::quiet_NaN();
  double energy_paper_j = 0.0, energy_electrical_j = 0.0;
  double peak_voltage_v = 0.0, peak_current_a = 0.0;
  std::uint64_t samples = 0;
};

class MoveFiguresAccumulator {
 public:
  MoveFiguresAccumulator() = default;
  /// rows[n].timing set by the caller; every other member is written here.
  MoveFiguresAccumulator(std::span<MoveFigures> rows, double band_fraction, double nominal_resistance_ohm,
                         double nominal_backemf_v_s_per_rad) noexcept
      : rows_(rows), band_(band_fraction), km_(nominal_backemf_v_s_per_rad), inverse_r_(1.0 / nominal_resistance_ohm) {
    for (MoveFigures& r : rows_) r = MoveFigures{r.timing};
  }

  template <typename Scalar>
  void add(const SampleRecord<Scalar>& rec, double sample_time_s) noexcept {
    const double t = double(rec.t_s);
    const double v = double(rec.voltage_v);
    const double previous_electrical = electrical_;
    electrical_ = double(rec.energy_electrical_j);
    while (current_ < rows_.size() && !(t < rows_[current_].timing.end_s - 1e-9 * sample_time_s)) finish(current_++);
    if (current_ >= rows_.size() || t < rows_[current_].timing.start_s - 1e-9 * sample_time_s) return;
    MoveFigures& row = rows_[current_];
    const SegmentTiming& s = row.timing;
    State& st = state_;
    if (row.samples == 0) st = State{};
    ++row.samples;
    const double theta = double(rec.theta_rad), tau = t - s.start_s;
    const double d = s.target_rad - s.from_rad;
    const double dir = d >= 0.0 ? 1.0 : -1.0, size = std::abs(d);
    if (size > 0.0) {
      const double progress = dir * (theta - s.from_rad);
      if (!(st.t10 >= 0.0) && progress >= 0.1 * size) st.t10 = tau;
      if (!(st.t90 >= 0.0) && progress >= 0.9 * size) st.t90 = tau;
      st.peak_excess = std::max(st.peak_excess, dir * (theta - s.target_rad));
      const bool inside = std::abs(theta - s.target_rad) <= band_ * size;
      if (!inside) st.first_after_outside = -1.0;
      else if (st.first_after_outside < 0.0) st.first_after_outside = tau;
      st.last_inside = inside;
    }
    const double dwell_half = s.arrive_s + 0.5 * (s.end_s - s.arrive_s);
    const double settle_from = std::isfinite(s.end_s) ? dwell_half : s.arrive_s;
    if (t >= settle_from - 1e-9 * sample_time_s) {
      st.sum_abs_error += std::abs(s.target_rad - theta);
      ++st.error_samples;
    }
    row.energy_paper_j += v * (v - km_ * double(rec.omega_meas_rad_per_s)) * inverse_r_ * sample_time_s;
    row.energy_electrical_j += electrical_ - previous_electrical;
    row.peak_voltage_v = std::max(row.peak_voltage_v, std::abs(v));
    row.peak_current_a = std::max(row.peak_current_a, std::abs(double(rec.current_a)));
  }

  /// Completes the row in progress (call once after the last sample).
  void finish() noexcept {
    if (current_ < rows_.size()) finish(current_++);
  }

 private:
  struct State {
    double t10 = -1.0, t90 = -1.0, peak_excess = -std::numeric_limits<double>::infinity();
    double first_after_outside = 0.0;  // τ of the first sample of the current inside run, −1 while outside
    bool last_inside = false;
    double sum_abs_error = 0.0;
    std::uint64_t error_samples = 0;
  };

  void finish(std::size_t n) noexcept {
    MoveFigures& row = rows_[n];
    if (row.samples == 0) return;
    const State& st = state_;
    const double size = std::abs(row.timing.target_rad - row.timing.from_rad);
    if (size > 0.0) {
      row.rise_time_s = st.t10 >= 0.0 && st.t90 >= 0.0 ? st.t90 - st.t10 : std::numeric_limits<double>::quiet_NaN();
      row.settling_time_s = st.last_inside && st.first_after_outside >= 0.0 ? st.first_after_outside
                                                                             : std::numeric_limits<double>::quiet_NaN();
      row.overshoot_pct = 100.0 * std::max(0.0, st.peak_excess) / size;
    }
    if (st.error_samples > 0) row.steady_state_error_rad = st.sum_abs_error / double(st.error_samples);
    state_ = State{};
  }

  std::span<MoveFigures> rows_{};
  double band_ = 0.02, km_ = 0.042, inverse_r_ = 1.0 / 8.4;
  std::size_t current_ = 0;
  double electrical_ = 0.0;
  State state_{};
};

}  // namespace dcservo
