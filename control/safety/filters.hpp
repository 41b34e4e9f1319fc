// The two small pieces of state every test of the safety monitor uses. RT-safe, header only.
#pragma once

#include <cmath>
#include <numbers>

namespace shake::control::safety {

/// First-order low-pass y += (1 - alpha) (x - y), alpha = exp(-2 pi f / fs).
struct LowPass {
  double alpha = 0;
  double y = 0;
  bool primed = false;

  static double pole(double f_hz, double fs_hz) {
    return std::exp(-2.0 * std::numbers::pi * f_hz / fs_hz);
  }
  double step(double x) noexcept {
    y = primed ? alpha * y + (1.0 - alpha) * x : x;  // starts at the first input: no transient
    primed = true;
    return y;
  }
  void reset() noexcept { primed = false; }
};

/// A test must fail `need` ticks in a row before it trips (noise spikes do not).
struct Persistence {
  int need = 1;
  int count = 0;
  bool step(bool failing) noexcept {
    count = failing ? count + 1 : 0;
    return count >= need;
  }
};

}  // namespace shake::control::safety
