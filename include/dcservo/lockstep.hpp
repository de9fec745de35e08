// dcservo/lockstep.hpp — independent closed loops stepped in lockstep.
//
// run_lockstep(lanes, sink) steps sample k of lane 0, of lane 1, …, of the
// last lane, then sample k+1 of each, until every lane is done or stopped.
// A single run is bound by the latency of its loop-carried chain (measured
// angle → estimate → switching gain → voltage → plant → angle), not by its
// arithmetic; the lanes share no state, so the CPU overlaps one lane's chain
// with the next lane's (docs/performance.md, "Lockstep lanes").
//
// Bit identity: each lane executes ClosedLoop::step_as, which is the body of
// its own run(), on its own state, in the same operation order; nothing is
// combined across lanes. A lane's records and figures are therefore those of
// its run alone, whatever the lane count or the other lanes. A lane whose
// plant has a mode event in a sample (stick-slip friction, a driver limit, a
// schedule change, a fault) takes that branch by itself.
//
// Inputs: up to kMaxLanes loops (not done: each runs its remaining samples;
// lanes may have different sample counts), and sink(lane, record) which
// returns void, or bool: false ends that lane after that sample.
// Preconditions: the loops are distinct objects. Lanes that do not all hold
// lane 0's sensor and controller types are run one after another instead
// (the same records, in lane order); callers group runs by controller type.
// No allocation; noexcept when the sink is.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <type_traits>
#include <utility>

#include "dcservo/closed_loop.hpp"

namespace dcservo {

/// The most lanes one lockstep group steps (the CPU's out-of-order window
/// holds about two to four samples of different lanes; more lanes only add
/// cache traffic).
inline constexpr std::size_t kMaxLanes = 8;

namespace detail {
template <typename Sink, typename Scalar>
using LaneSinkResult = decltype(std::declval<Sink&>()(std::size_t{}, std::declval<const SampleRecord<Scalar>&>()));

/// Hands r to the sink; false when the sink ends the lane.
template <typename Scalar, typename Sink>
DCSERVO_ALWAYS_INLINE bool hand_to_sink(Sink& sink, std::size_t lane, const SampleRecord<Scalar>& r) {
  if constexpr (std::is_same_v<LaneSinkResult<Sink, Scalar>, bool>) {
    return sink(lane, r);
  } else {
    sink(lane, r);
    return true;
  }
}
}  // namespace detail

/// Runs every lane's remaining samples (see the header comment).
template <typename Scalar, typename Sink>
void run_lockstep(std::span<ClosedLoop<Scalar>* const> lanes, Sink&& sink) noexcept(
    noexcept(sink(std::size_t{}, std::declval<const SampleRecord<Scalar>&>()))) {
  using Result = detail::LaneSinkResult<Sink, Scalar>;
  static_assert(std::is_void_v<Result> || std::is_same_v<Result, bool>, "a lane sink returns void or bool");
  const auto alone = [&](std::size_t lane) {
    lanes[lane]->run([&](const SampleRecord<Scalar>& r) { return detail::hand_to_sink(sink, lane, r); });
  };
  if (lanes.empty()) return;
  if (lanes.size() == 1 || lanes.size() > kMaxLanes) {
    for (std::size_t lane = 0; lane < lanes.size(); ++lane) alone(lane);
    return;
  }
  ClosedLoop<Scalar>& first = *lanes[0];
  first.visit_held([&](auto& sensor, auto& controller) {
    using Sensor = std::remove_reference_t<decltype(sensor)>;
    using Controller = std::remove_reference_t<decltype(controller)>;
    for (ClosedLoop<Scalar>* lane : lanes)
      if (!lane->template holds<Sensor, Controller>()) {
        for (std::size_t n = 0; n < lanes.size(); ++n) alone(n);
        return;
      }
    std::array<bool, kMaxLanes> active{};
    std::size_t running = 0;
    for (std::size_t n = 0; n < lanes.size(); ++n) running += (active[n] = !lanes[n]->done());
    while (running > 0) {
      for (std::size_t n = 0; n < lanes.size(); ++n) {
        if (!active[n]) continue;
        ClosedLoop<Scalar>& loop = *lanes[n];
        const SampleRecord<Scalar> r = loop.template step_as<Sensor, Controller>();
        if (!detail::hand_to_sink(sink, n, r) || loop.done()) {
          active[n] = false;
          --running;
        }
      }
    }
  });
}

}  // namespace dcservo
