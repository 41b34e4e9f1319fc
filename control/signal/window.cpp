#include "control/signal/window.hpp"

#include <cmath>
#include <numbers>

namespace shake::control {

Eigen::VectorXd hann_window(Eigen::Index n) {
  Eigen::VectorXd w(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    w[t] = 0.5 -
           0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(t) / static_cast<double>(n));
  }
  return w;
}

double cosine_ramp(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return 0.5 - 0.5 * std::cos(std::numbers::pi * u);
}

double band_gain(double f_hz, double lo_hz, double hi_hz, double lo_width_hz, double hi_width_hz) {
  if (f_hz < lo_hz) {
    if (lo_width_hz <= 0.0) return 0.0;
    return cosine_ramp((f_hz - (lo_hz - lo_width_hz)) / lo_width_hz);
  }
  if (f_hz > hi_hz) {
    if (hi_width_hz <= 0.0) return 0.0;
    return cosine_ramp(((hi_hz + hi_width_hz) - f_hz) / hi_width_hz);
  }
  return 1.0;
}

}  // namespace shake::control
