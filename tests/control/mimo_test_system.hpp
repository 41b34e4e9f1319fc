// A known 6 x 6 MIMO system for the identification tests: y_i = sum_j G_ij x_j, each G_ij a
// bilinear-transform second-order low-pass with its own gain, corner and damping (coupling
// on every off-diagonal). Its exact frequency response is the closed form of the biquads.
#pragma once

#include <cmath>
#include <numbers>

#include "control/signal/spectra.hpp"

namespace shake::test {

struct Biquad {
  double b0, b1, b2, a1, a2;

  static Biquad low_pass(double gain, double f0_hz, double zeta, double fs_hz) {
    const double k = std::tan(std::numbers::pi * f0_hz / fs_hz);
    const double a0 = 1.0 + 2.0 * zeta * k + k * k;
    const double b = gain * k * k / a0;
    return {b, 2.0 * b, b, 2.0 * (k * k - 1.0) / a0, (1.0 - 2.0 * zeta * k + k * k) / a0};
  }
  [[nodiscard]] control::cplx response(double f_hz, double fs_hz) const {
    const control::cplx z1 = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / fs_hz);
    return (b0 + z1 * (b1 + z1 * b2)) / (1.0 + z1 * (a1 + z1 * a2));
  }
  [[nodiscard]] Eigen::VectorXd filter(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y(x.size());
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (Eigen::Index t = 0; t < x.size(); ++t) {
      const double v = b0 * x[t] + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = x[t], y2 = y1, y1 = v;
      y[t] = v;
    }
    return y;
  }
};

struct MimoSystem {
  static constexpr int n = 6;
  double fs_hz = 1000.0;
  Biquad g[n][n];

  explicit MimoSystem(double fs) : fs_hz(fs) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        g[i][j] = i == j ? Biquad::low_pass(1.0, 8.0 + 2.0 * i, 0.5, fs)
                         : Biquad::low_pass(((i + j) % 2 ? -0.2 : 0.15), 10.0 + i + j, 0.6, fs);
      }
  }
  [[nodiscard]] control::TimeSignals respond(const control::TimeSignals& x) const {
    control::TimeSignals y = control::TimeSignals::Zero(x.rows(), n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) y.col(i) += g[i][j].filter(x.col(j));
    return y;
  }
  [[nodiscard]] Eigen::MatrixXcd response(double f_hz) const {
    Eigen::MatrixXcd h(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) h(i, j) = g[i][j].response(f_hz, fs_hz);
    return h;
  }
};

}  // namespace shake::test
