// Seeded Gaussian noise, bit-identical for a given seed on a given build.
//
// xoshiro256** (Blackman & Vigna) seeded through splitmix64, and normal deviates by
// Marsaglia's polar method (pairs, the second one cached). Our own generator rather than
// <random>'s distributions, whose algorithms differ between standard libraries.
#pragma once

#include <array>
#include <cstdint>

namespace shake::plant {

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed);
  /// Uniform 64-bit word.
  std::uint64_t next();
  /// Uniform in [0, 1).
  double uniform();
  /// Standard normal N(0, 1).
  double normal();

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace shake::plant
