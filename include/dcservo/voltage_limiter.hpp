// dcservo/voltage_limiter.hpp — docs/model.md §4, step 4: the voltage applied.
//
//   v(k) = clamp(v_cmd(k), −V_max, V_max);  a non-finite v_cmd gives v(k) = 0
//   and the fault flag `non_finite_command`.
// Output: the applied voltage and whether it saturated. Precondition: V_max > 0
// (a non-finite or non-positive V_max applies 0 V and flags `bad_limit`).
#pragma once

#include <cmath>

#include "dcservo/inline.hpp"

namespace dcservo {

/// The flags are one-bit fields in one byte: GCC then copies the struct
/// without the overlapping 4-byte move over the last byte of the voltage
/// and the three flag bytes, whose store-to-load forwarding stalls the
/// loop (docs/performance.md, "Where the time of the sixteen runs goes").
template <typename Scalar>
struct LimitedVoltage {
  Scalar voltage_v = Scalar(0);
  bool saturated : 1 = false;
  bool non_finite_command : 1 = false;
  bool bad_limit : 1 = false;
};

template <typename Scalar>
[[nodiscard]] DCSERVO_ALWAYS_INLINE constexpr LimitedVoltage<Scalar> limit_voltage(Scalar command_v, Scalar limit_v) noexcept {
  LimitedVoltage<Scalar> out;
  if (!(limit_v > Scalar(0)) || !std::isfinite(limit_v)) {
    out.bad_limit = true;
    return out;
  }
  if (!std::isfinite(command_v)) {
    out.non_finite_command = true;
    return out;
  }
  if (command_v > limit_v) {
    out.voltage_v = limit_v;
    out.saturated = true;
  } else if (command_v < -limit_v) {
    out.voltage_v = -limit_v;
    out.saturated = true;
  } else {
    out.voltage_v = command_v;
  }
  return out;
}

}  // namespace dcservo
