// dcservo/any_sensor.hpp — the sensor model of a scenario (`ideal` or
// `encoder`, docs/model.md §2), held by value without heap.
//
// Input: the true motor state at t_k and Ts. Output: the Measurement the
// controller sees.
#pragma once

#include <utility>
#include <variant>

#include "dcservo/encoder_sensor.hpp"
#include "dcservo/ideal_sensor.hpp"

namespace dcservo {

template <typename Scalar>
class AnySensor {
 public:
  AnySensor() = default;
  template <typename S>
  AnySensor(S sensor) noexcept : held_(std::move(sensor)) {}  // NOLINT: implicit by design

  void reset() noexcept {
    std::visit([](auto& s) { s.reset(); }, held_);
  }
  [[nodiscard]] Measurement<Scalar> sample(const MotorState<Scalar>& truth, Scalar period_s) noexcept {
    return std::visit([&](auto& s) { return s.sample(truth, period_s); }, held_);
  }
  /// Calls f(held sensor) (see AnyController::visit).
  template <typename F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), held_);
  }

 private:
  std::variant<IdealSensor<Scalar>, EncoderSensor<Scalar>> held_{};
};

}  // namespace dcservo
