// dcservo/robust_estimator_fields.hpp — the keys of RobustEstimatorParameters
// (robust_estimator.hpp; docs/robust-estimation.md), one entry per member, in
// the form of parameter_fields.hpp. Â and B̂ start at θ̂(0) of `initial_estimate`;
// B̂'s bounds are no member here: the constructor takes the estimator's BBounds
// (b_min, b_max of [controller.estimator]; parameter_estimate.hpp).
#pragma once

#include "dcservo/parameter_fields.hpp"
#include "dcservo/robust_estimator.hpp"

namespace dcservo {

template <typename Scalar>
constexpr auto fields(FieldsOf<RobustEstimatorParameters<Scalar>>) noexcept {
  using P = RobustEstimatorParameters<Scalar>;
  namespace r = ranges;
  return std::tuple{
      field("filter_bandwidth_rad_per_s", &P::filter_bandwidth_rad_per_s, "rad/s", r::positive,
            "λ_f of the state-variable filter λ_f²/(s+λ_f)²."),
      field("directional_forgetting", &P::directional_forgetting, "1", r::unit_open_closed,
            "λ, the share of information kept along each new regressor."),
      slice("initial_estimate", &P::initial_estimate, 0, 2, "1/s, rad/(s²·V)", r::real, "θ̂(0) = [Â, B̂]."),
      slice("initial_load_estimate", &P::initial_estimate, 2, 1, "rad/s²", r::real, "d̂(0)."),
      slice("prior_covariance", &P::prior_covariance, 0, 2, "", r::positive,
            "P₀ of Â, B̂ (the prior; P never exceeds it)."),
      slice("load_prior_covariance", &P::prior_covariance, 2, 1, "", r::positive, "P₀ of d̂."),
      field("information_trace_max", &P::information_trace_max, "", r::positive,
            "Bound on the trace of the information above the prior."),
      field("a_min", &P::a_min, "1/s", r::nonnegative, "Â is projected to ≥ a_min."),
      field("a_max", &P::a_max, "1/s", r::nonnegative, "Â is projected to ≤ a_max."),
      field("load_max_rad_per_s2", &P::load_max_rad_per_s2, "rad/s²", r::nonnegative, "|d̂| is projected to ≤ this."),
      field("voltage_gate_v", &P::voltage_gate_v, "V", r::nonnegative,
            "No update while |v_f| and |ω_f| are both below their gates."),
      field("velocity_gate_rad_per_s", &P::velocity_gate_rad_per_s, "rad/s", r::nonnegative,
            "Velocity gate of the excitation test."),
      field("outlier_threshold", &P::outlier_threshold, "1", r::positive,
            "Prediction errors are clipped to ± this many running RMS."),
      field("glitch_threshold_rad", &P::glitch_threshold_rad, "rad", r::positive,
            "An angle this far from its prediction is rejected."),
      field("max_glitch_run_s", &P::max_glitch_run_s, "s", r::nonnegative,
            "A run of rejected glitches longer than this is a real jump of the angle: the filters restart there."),
      field("settle_time_constants", &P::settle_time_constants, "1", r::nonnegative,
            "After a fault restart or a glitch, no update for this many 1/λ_f."),
      field("change_threshold", &P::change_threshold, "1", Range{1.0, r::kInf, true, true},
            "A change is detected when the running mean of ε̃²/s² exceeds this."),
      field("change_memory_s", &P::change_memory_s, "s", r::positive,
            "Time constant of the change detector's running mean (≥ sample_time_s)."),
      field("change_holdoff_s", &P::change_holdoff_s, "s", r::nonnegative,
            "No second detection within this time of samples the detector sees; also the load-step guard's pause "
            "after the start and a change restart."),
      field("restart_filters_on_change", &P::restart_filters_on_change, "", r::real,
            "On a detected change of (A, B), start the λ_f filters again from that sample (with ω₀ for their "
            "free response) so the regression sees the new plant only."),
      field("restart_settle_level", &P::restart_settle_level, "1", r::unit_open,
            "After a filter restart, no regression until c_f has risen to this level."),
      field("load_step_ratio", &P::load_step_ratio, "1", r::nonnegative,
            "A detected change with |d̂ − d̄| > this·(|Â ω_f| + |B̂ v_f|) is taken for a load step (information "
            "reset, no filter restart)."),
      field("load_highpass_rad_per_s", &P::load_highpass_rad_per_s, "rad/s", r::nonnegative,
            "λ_h of the high-pass that keeps a constant load out of the (A, B) regression; 0 puts d̂ into it."),
      field("load_step_threshold", &P::load_step_threshold, "1", r::nonnegative,
            "κ_d of the load-step guard: no (A, B) update while |d̂ − d̄| > κ_d·RMS; 0 disables it."),
      field("load_filter_bandwidth_rad_per_s", &P::load_filter_bandwidth_rad_per_s, "rad/s", r::nonnegative,
            "λ_d of the second state-variable filter d̂ is computed from; 0 uses λ_f."),
  };
}
static_assert(lists_every_member<RobustEstimatorParameters<double>>());

template <typename Scalar>
constexpr Violation relations(const RobustEstimatorParameters<Scalar>& p) noexcept {
  if (!(p.a_max >= p.a_min))
    return {"a_max", double(p.a_max), {double(p.a_min), ranges::kInf, false, true}, "a_max must be ≥ a_min"};
  return {};
}

}  // namespace dcservo
