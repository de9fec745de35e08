// dcservo/estimator.hpp — the estimator a sliding mode controller owns,
// selected by `method` in [controller.estimator].
//
// `paper`: RlsMultiForgetting (Eqs. 5–15) on the measured velocity.
// Inputs per sample: measurement θ_m(k), ω_m(k), v(k−1) applied, Ts.
// Output: θ̂ = [Â, B̂] and B̂ projected to [b_min, b_max] for the control law.
// Preconditions: those of the selected method; 0 < b_min ≤ b_max.
#pragma once

#include <limits>

#include "dcservo/measurement.hpp"
#include "dcservo/parameter_estimate.hpp"
#include "dcservo/rls_multi_forgetting.hpp"

namespace dcservo {

enum class EstimatorMethod { paper };

template <typename Scalar>
struct EstimatorParameters {
  EstimatorMethod method = EstimatorMethod::paper;
  RlsParameters<Scalar> rls{};
  Scalar b_min = Scalar(1);
  Scalar b_max = std::numeric_limits<Scalar>::infinity();
};

template <typename Scalar>
class Estimator {
 public:
  Estimator() = default;
  explicit Estimator(const EstimatorParameters<Scalar>& p) noexcept : parameters_(p), rls_(p.rls) {}

  void reset() noexcept { rls_.reset(); }
  void update(const Measurement<Scalar>& m, Scalar previous_voltage_v, Scalar sample_time_s) noexcept {
    (void)rls_.update(m.velocity_rad_per_s, previous_voltage_v, sample_time_s);
  }
  [[nodiscard]] ParameterEstimate<Scalar> estimate() const noexcept { return rls_.estimate(); }
  [[nodiscard]] Scalar b_for_control() const noexcept {
    return project_b(estimate().b, parameters_.b_min, parameters_.b_max);
  }
  [[nodiscard]] const std::array<Scalar, 2>& covariance() const noexcept { return rls_.covariance(); }
  [[nodiscard]] const EstimatorParameters<Scalar>& parameters() const noexcept { return parameters_; }
  [[nodiscard]] const RlsMultiForgetting<Scalar>& rls() const noexcept { return rls_; }

 private:
  EstimatorParameters<Scalar> parameters_{};
  RlsMultiForgetting<Scalar> rls_{};
};

}  // namespace dcservo
