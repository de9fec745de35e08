// dcservo/gaussian_noise.hpp — seeded, allocation-free N(0, 1) generator.
//
// splitmix64 for uniform bits, Box–Muller (both outputs used) for normal
// deviates: bounded work per call (no rejection loop), identical sequence on
// every platform for a given seed. Precondition: none (any seed is valid).
#pragma once

#include <cmath>
#include <cstdint>

namespace dcservo {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed = 0) noexcept : state_(seed) {}
  void reset(std::uint64_t seed) noexcept {
    state_ = seed;
    has_spare_ = false;
  }
  /// Uniform deviate in (0, 1].
  double uniform() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double(z >> 11) + 1.0) * 0x1.0p-53;
  }
  /// Standard normal deviate.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    const double angle = 6.283185307179586 * uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace dcservo
