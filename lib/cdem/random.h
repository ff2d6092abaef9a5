#pragma once
// A seeded generator whose output is the same on every platform and standard library
// (std::uniform_real_distribution is not specified bit for bit).
#include <cmath>
#include <cstdint>

#include "cdem/common.h"

namespace cdem {

/// SplitMix64: small state, passes BigCrush, and trivially seedable.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  /// The whole state: Random(state()) continues the same sequence (for checkpoints).
  std::uint64_t state() const { return state_; }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n) { return static_cast<std::uint64_t>(uniform() * static_cast<double>(n)); }
  /// Uniformly distributed rotation (Shoemake, Graphics Gems III).
  Quat rotation() {
    const double u1 = uniform(), u2 = 2 * kPi * uniform(), u3 = 2 * kPi * uniform();
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return Quat(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
  }

 private:
  std::uint64_t state_;
};

}  // namespace cdem
