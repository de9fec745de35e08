// dcservo/measurement.hpp — what a controller sees at one sample instant.
//
// Outputs of a sensor model (ideal_sensor.hpp, encoder_sensor.hpp): measured
// angle θ_m [rad] and velocity ω_m [rad/s]. Either may be non-finite when a
// sensor fault is injected; consumers must treat that as a fault value.
#pragma once

namespace dcservo {

template <typename Scalar>
struct Measurement {
  Scalar angle_rad = Scalar(0);
  Scalar velocity_rad_per_s = Scalar(0);
};

}  // namespace dcservo
