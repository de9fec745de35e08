// dcservo/controller.hpp — one of the four controllers of the comparison
// (PID, LQR, SMC fixed ρ, SMC adaptive ρ), held by value without heap.
//
// `update` forwards to the held controller (see pid.hpp, lqr_controller.hpp,
// sliding_mode.hpp); `signals` exposes its internal signals (e, σ, ρ, Â, B̂, d̂),
// which is all the loop reads of a controller.
#pragma once

#include <utility>
#include <variant>

#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/sliding_mode.hpp"

namespace dcservo {

template <typename Scalar>
class AnyController {
 public:
  using Variant = std::variant<PidController<Scalar>, LqrController<Scalar>, SlidingModeController<Scalar>>;

  AnyController() = default;
  template <typename C>
  AnyController(C controller) noexcept : held_(std::move(controller)) {}  // NOLINT: implicit by design

  void reset() noexcept {
    std::visit([](auto& c) { c.reset(); }, held_);
  }
  [[nodiscard]] Scalar update(const ControlInput<Scalar>& in) noexcept {
    return std::visit([&](auto& c) { return c.update(in); }, held_);
  }
  [[nodiscard]] const ControllerSignals<Scalar>& signals() const noexcept {
    return std::visit([](const auto& c) -> const ControllerSignals<Scalar>& { return c.signals(); }, held_);
  }
  /// The held sliding mode controller, or nullptr (for inspection; the loop uses signals()).
  [[nodiscard]] const SlidingModeController<Scalar>* sliding_mode() const noexcept {
    return std::get_if<SlidingModeController<Scalar>>(&held_);
  }
  [[nodiscard]] const Variant& variant() const noexcept { return held_; }
  /// Calls f(held controller); a loop that visits once and then steps the
  /// concrete type avoids one dispatch per sample.
  template <typename F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), held_);
  }

 private:
  Variant held_{};
};

}  // namespace dcservo
