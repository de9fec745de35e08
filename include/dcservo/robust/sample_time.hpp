// dcservo/robust/sample_time.hpp — tunables in seconds turned into what one
// sample of period Ts needs: a whole number of samples, or the weight of a
// running mean.
//
//   samples_in(T, Ts) = round(T/Ts)     (0 for T ≤ 0, at most 10⁶)
//   memory_weight(τ, Ts) = Ts/τ         (a first-order running mean
//                                        m ← (1 − w) m + w x of time constant τ,
//                                        forward Euler; at most 1)
// Inputs: T, τ [s], Ts [s] > 0. Output: samples, or a weight in (0, 1].
// Preconditions: Ts > 0 and finite (the estimator checks it before it asks).
#pragma once

namespace dcservo::robust {

template <typename Scalar>
[[nodiscard]] int samples_in(Scalar seconds, Scalar sample_time_s) noexcept {
  const Scalar n = seconds / sample_time_s;
  if (!(n > Scalar(0))) return 0;
  return n > Scalar(1e6) ? 1000000 : int(n + Scalar(0.5));
}

template <typename Scalar>
[[nodiscard]] Scalar memory_weight(Scalar time_constant_s, Scalar sample_time_s) noexcept {
  const Scalar w = sample_time_s / time_constant_s;
  return w < Scalar(1) ? w : Scalar(1);
}

}  // namespace dcservo::robust
