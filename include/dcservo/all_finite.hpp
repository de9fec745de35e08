// dcservo/all_finite.hpp — whether every one of some values is finite, in one test.
//
//   all_finite(x₁, …, xₙ) = (Σ 0·xᵢ == Σ 0·xᵢ)
//
// 0·x is ±0 for a finite x and NaN for ±inf or NaN, and a sum of ±0 is ±0, so
// the sum is NaN exactly when some xᵢ is not finite. The same answer as a
// std::isfinite per value, with one comparison and branch for all of them (the
// per-sample checks of the loop). Inputs: floating-point values of one or more
// types (summed in their common type; a float's ±inf stays ±inf in double).
// Precondition: IEEE arithmetic without -ffinite-math-only / -ffast-math.
#pragma once

#include <type_traits>

namespace dcservo {

template <typename... T>
[[nodiscard]] constexpr bool all_finite(T... x) noexcept {
  using Common = std::common_type_t<T...>;
  static_assert(std::is_floating_point_v<Common>, "all_finite takes floating-point values");
  const Common zeros = (... + (Common(0) * Common(x)));
  return zeros == zeros;
}

}  // namespace dcservo
