// dcservo/ideal_sensor.hpp — the `ideal` sensor of docs/model.md §2.
//
// Output: θ_m = θ, ω_m = ω exactly at the sample instant. No state.
#pragma once

#include "dcservo/dc_motor.hpp"
#include "dcservo/measurement.hpp"

namespace dcservo {

template <typename Scalar>
class IdealSensor {
 public:
  void reset() noexcept {}
  [[nodiscard]] Measurement<Scalar> sample(const MotorState<Scalar>& truth, Scalar /*period_s*/) noexcept {
    return {truth.angle_rad, truth.velocity_rad_per_s};
  }
};

}  // namespace dcservo
