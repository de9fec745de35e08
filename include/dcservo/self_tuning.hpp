// dcservo/self_tuning.hpp — the self-tuning rule for the switching gain ρ
// (paper Table 1, Eqs. 31–32; docs/model.md §6).
//
//   D(k) = ω̇_d(k) + Â(k)·ω_m(k)                      (Eq. 31)
//   ρ(k) = (1 + r)·|D(k)| + α/2;  ρ(k) ← ρ_min if ρ(k) < ρ_min   (Eq. 32, Table 1)
// Inputs: ω̇_d [rad/s²], Â [1/s], ω_m [rad/s]. Output: ρ [rad/s²].
// Preconditions: r ≥ 0, α ≥ 0, ρ_min ≥ 0 (the paper takes r ∈ (0, 1)).
//
// reaching = "aware" (an extension, docs/model.md §6 "Reaching-aware
// self-tuning"; default "paper"): at the first sample k₀ of each segment
// (the reference's segment index changes, reference.hpp) the rule adds
//   ρ_R(k) = ρ_R0·max(0, 1 − (k − k₀)Ts/T_r),  ρ_R0 = 2|σ(k₀)|/T_r
// to Eq. 32 until σ first leaves the sign it had at k₀ (the surface is
// reached), then 0 for the rest of the segment: ρ = ρ_paper + ρ_R ≥ ρ_paper,
// so the paper's Lyapunov inequality still holds, and ∫ρ_R dt = |σ(k₀)|
// reaches the surface within T_r = reaching_time_s.
#pragma once

#include <cmath>

#include <array>
#include <cstdint>

#include "dcservo/parameter_fields.hpp"

namespace dcservo {

/// How ρ starts a segment: the paper's rule alone, or with the reaching term ρ_R.
enum class ReachingMode { paper, aware };
constexpr std::array<EnumText<ReachingMode>, 2> enum_table(EnumTag<ReachingMode>) noexcept {
  return {{{"paper", ReachingMode::paper}, {"aware", ReachingMode::aware}}};
}

template <typename Scalar>
struct SelfTuningParameters {
  Scalar r = Scalar(0.5);                 // increase ratio r
  Scalar alpha = Scalar(20);              // reduction α
  Scalar rho_min = Scalar(20);            // ρ_min
  ReachingMode reaching = ReachingMode::paper;
  Scalar reaching_time_s = Scalar(0.1);   // T_r (docs/model.md §6: why 0.1 s)
};

template <typename Scalar>
constexpr auto fields(FieldsOf<SelfTuningParameters<Scalar>>) noexcept {
  using P = SelfTuningParameters<Scalar>;
  return std::tuple{
      field("r", &P::r, "1", ranges::nonnegative, "Increase ratio r of the self-tuning rule."),
      field("alpha", &P::alpha, "rad/s²", ranges::nonnegative, "Reduction α of the self-tuning rule."),
      field("rho_min", &P::rho_min, "rad/s²", ranges::nonnegative, "Lower bound ρ_min of the self-tuned ρ."),
      field("reaching", &P::reaching, "", ranges::real,
            "paper: ρ by Eq. 32 alone; aware: plus a reaching term restarted at each new segment of the "
            "reference, reaching the sliding surface within reaching_time_s (docs/model.md §6)."),
      field("reaching_time_s", &P::reaching_time_s, "s", Range{0.0, 1e3, true, false},
            "Time T_r within which the reaching term brings σ to 0 (docs/model.md §6).", "aware"),
  };
}
static_assert(lists_every_member<SelfTuningParameters<double>>());

/// Eq. 31: the disturbance estimate D(k).
template <typename Scalar>
[[nodiscard]] constexpr Scalar disturbance_estimate(Scalar desired_acceleration, Scalar a_hat,
                                                    Scalar velocity) noexcept {
  return desired_acceleration + a_hat * velocity;
}

/// Eq. 32 with the lower bound of Table 1.
template <typename Scalar>
[[nodiscard]] inline Scalar self_tuned_rho(const SelfTuningParameters<Scalar>& p,
                                           Scalar disturbance) noexcept {
  const Scalar rho = (Scalar(1) + p.r) * std::abs(disturbance) + p.alpha / Scalar(2);
  return rho >= p.rho_min ? rho : p.rho_min;  // NaN → ρ_min
}

/// The reaching term ρ_R of reaching = "aware" (header comment); state of one controller.
template <typename Scalar>
class ReachingTerm {
 public:
  void reset() noexcept { *this = ReachingTerm{}; }

  /// ρ_R(k) for the segment index and σ of sample k, Ts and T_r.
  [[nodiscard]] Scalar update(std::uint64_t segment, Scalar sigma, Scalar sample_time_s, Scalar reaching_time_s) noexcept {
    if (!started_ || segment != segment_) {
      started_ = true;
      segment_ = segment;
      elapsed_s_ = Scalar(0);
      sign_ = sigma > Scalar(0) ? 1 : (sigma < Scalar(0) ? -1 : 0);
      initial_ = std::isfinite(double(sigma)) ? Scalar(2) * std::abs(sigma) / reaching_time_s : Scalar(0);
      reached_ = sign_ == 0;
    } else {
      elapsed_s_ += sample_time_s;
      const int s = sigma > Scalar(0) ? 1 : (sigma < Scalar(0) ? -1 : 0);
      if (s != sign_) reached_ = true;
    }
    if (reached_) return Scalar(0);
    const Scalar left = Scalar(1) - elapsed_s_ / reaching_time_s;
    return left > Scalar(0) ? initial_ * left : Scalar(0);
  }

 private:
  bool started_ = false, reached_ = true;
  std::uint64_t segment_ = 0;
  int sign_ = 0;
  Scalar elapsed_s_ = Scalar(0), initial_ = Scalar(0);
};

}  // namespace dcservo
