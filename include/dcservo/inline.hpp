// dcservo/inline.hpp — inlining hints for the per-sample path.
//
// DCSERVO_ALWAYS_INLINE marks the small functions every sample calls
// (ClosedLoop::step_with and what it calls): GCC and clang then inline them
// even into a large caller, such as a run that also records, polls and
// checks divergence, where their own heuristics stop inlining. DCSERVO_NOINLINE
// keeps the other branch of a fast path out of the loop body: DcMotor's step
// other than exact ZOH at the prepared period (a new period, or RK4, which
// costs 40 derivative evaluations a sample anyway), the injection of
// configured sensor faults, and the robust estimator's update inside a
// sliding mode controller (the paper estimator's sample then keeps its
// registers). DCSERVO_ALWAYS_INLINE_LAMBDA is the same hint for a lambda's
// call operator, written after its parameter list (`[&](int i)
// DCSERVO_ALWAYS_INLINE_LAMBDA { ... }`): a lambda takes no `inline`, and
// there the standard `[[gnu::always_inline]]` would appertain to the type and
// be ignored (before the parameter list it is C++23), so it is the GNU
// attribute, which GCC and clang apply to the operator. Other compilers get a
// plain `inline` and nothing.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define DCSERVO_ALWAYS_INLINE [[gnu::always_inline]] inline
#define DCSERVO_ALWAYS_INLINE_LAMBDA __attribute__((always_inline))
#define DCSERVO_NOINLINE [[gnu::noinline]]
#else
#define DCSERVO_ALWAYS_INLINE inline
#define DCSERVO_ALWAYS_INLINE_LAMBDA
#define DCSERVO_NOINLINE
#endif
