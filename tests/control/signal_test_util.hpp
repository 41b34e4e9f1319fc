// Shared helpers of the signal/identify/reference tests: seeded noise and sine signals.
#pragma once

#include <cmath>
#include <numbers>
#include <random>

#include "control/signal/spectra.hpp"

namespace shake::test {

inline control::TimeSignals white_noise(Eigen::Index n, Eigen::Index channels, unsigned seed,
                                        double sigma = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, sigma);
  control::TimeSignals x(n, channels);
  for (Eigen::Index c = 0; c < channels; ++c)
    for (Eigen::Index t = 0; t < n; ++t) x(t, c) = normal(rng);
  return x;
}

inline Eigen::VectorXd sine(Eigen::Index n, double fs_hz, double f_hz, double amplitude,
                            double phase = 0.0) {
  Eigen::VectorXd x(n);
  for (Eigen::Index t = 0; t < n; ++t)
    x[t] = amplitude *
           std::sin(2.0 * std::numbers::pi * f_hz * static_cast<double>(t) / fs_hz + phase);
  return x;
}

}  // namespace shake::test
