// Helpers for plant_sim tests: the shipped rigs, frequency estimates from simulated signals.
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test {

/// Frequency of an oscillation from its interpolated upward crossings of `mean` (first to last);
/// a decaying one must be given its final value (its crossings of it are evenly spaced).
inline double zero_crossing_frequency(const std::vector<double>& y, double dt, double mean = 0.0) {
  double first = -1, last = -1;
  int crossings = 0;
  for (std::size_t i = 1; i < y.size(); ++i) {
    const double a = y[i - 1] - mean, b = y[i] - mean;
    if (a < 0 && b >= 0) {
      const double t = (static_cast<double>(i - 1) + a / (a - b)) * dt;
      if (first < 0) first = t;
      last = t;
      ++crossings;
    }
  }
  return crossings > 1 ? (crossings - 1) / (last - first) : 0.0;
}

/// Amplitude of the component of y at frequency f (least-squares sine + cosine fit over a
/// whole number of periods taken from the end of y).
inline double amplitude_at(const std::vector<double>& y, double dt, double f) {
  const double period = 1.0 / f;
  const double span = std::floor(static_cast<double>(y.size()) * dt * 0.4 / period) * period;
  const auto n = static_cast<std::size_t>(std::lround(span / dt));
  double sc = 0, ss = 0, cc = 0, ys = 0, yc = 0;
  for (std::size_t i = y.size() - n; i < y.size(); ++i) {
    const double w = 2.0 * std::numbers::pi * f * static_cast<double>(i) * dt;
    const double s = std::sin(w), c = std::cos(w);
    ss += s * s;
    cc += c * c;
    sc += s * c;
    ys += y[i] * s;
    yc += y[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return std::hypot(a, b);
}

/// Refines the peak of g(f) on [lo, hi]: a coarse grid, then finer grids around the best.
template <class F>
double peak_frequency(F&& g, double lo, double hi, double coarse_step, double fine_step) {
  double best = lo, best_value = -1;
  for (double f = lo; f <= hi + 1e-9; f += coarse_step) {
    const double v = g(f);
    if (v > best_value) best_value = v, best = f;
  }
  const double centre = best;
  for (double f = centre - coarse_step; f <= centre + coarse_step + 1e-9; f += fine_step) {
    const double v = g(f);
    if (v > best_value) best_value = v, best = f;
  }
  return best;
}

}  // namespace shake::test
