// ADC and DAC quantisation of a bipolar converter.
//
// An n-bit converter over +-range has the step q = range / 2^(n-1) and codes
// -2^(n-1) .. 2^(n-1) - 1; a value maps to round(v / q), clipped to the code range, times q.
// So zero is exact, the top of the range clips one step short of +range (as real converters
// do), and anything outside the range saturates. A NaN input saturates to zero (an open
// input reads as mid-scale).
#pragma once

#include <algorithm>
#include <cmath>

namespace shake::plant {

struct Converter {
  double range = 1.0;
  int bits = 16;

  [[nodiscard]] double step() const { return range / std::ldexp(1.0, bits - 1); }

  [[nodiscard]] double quantise(double v) const {
    if (std::isnan(v)) return 0.0;
    const double full = std::ldexp(1.0, bits - 1);
    const double code = std::clamp(std::nearbyint(v / range * full), -full, full - 1.0);
    return code * step();
  }
};

}  // namespace shake::plant
