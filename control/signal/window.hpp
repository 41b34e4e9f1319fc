// Spectral windows and smooth ramps.
//
// Periodic Hann (DFT-even, the Welch window):  w[t] = 0.5 - 0.5 cos(2 pi t / n),  t = 0..n-1.
// Raised-cosine ramp on [0, 1]:                r(u) = 0.5 - 0.5 cos(pi u),  r(0) = 0, r(1) = 1.
#pragma once

#include <Eigen/Core>

namespace shake::control {

/// Periodic Hann window of n points (sum of squares = 3n/8).
Eigen::VectorXd hann_window(Eigen::Index n);

/// Raised-cosine ramp, clamped: 0 for u <= 0, 1 for u >= 1, smooth (C1) in between.
double cosine_ramp(double u);

/// Gain of a band [lo, hi] with raised-cosine edges that reach 0 at lo - lo_width and at
/// hi + hi_width (a zero width makes that edge sharp).
double band_gain(double f_hz, double lo_hz, double hi_hz, double lo_width_hz, double hi_width_hz);

}  // namespace shake::control
