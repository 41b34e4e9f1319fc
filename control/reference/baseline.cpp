#include "control/reference/baseline.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "control/signal/integrate.hpp"

namespace shake::control {

void detrend(TimeSignals& a) {
  const Eigen::Index n = a.rows();
  if (n < 2) {
    a.setZero();
    return;
  }
  // Centred time so that the two normal equations decouple.
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  const double tt = t.squaredNorm();
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    const double mean = a.col(c).mean();
    const double slope = t.dot(a.col(c)) / tt;
    a.col(c) -= (mean + slope * t.array()).matrix();
  }
}

void baseline_correct(TimeSignals& a, double dt_s) {
  const Eigen::Index n = a.rows();
  if (n < 4) return;
  TimeSignals phi(n, 2);
  for (Eigen::Index t = 0; t < n; ++t) {
    const double tau = static_cast<double>(t) / static_cast<double>(n - 1);
    const double s = std::sin(std::numbers::pi * tau);
    phi(t, 0) = s * s;
    phi(t, 1) = s * s * (tau - 0.5);
  }
  const TimeSignals phi_v = integrate(phi, dt_s);
  const TimeSignals phi_d = integrate(phi_v, dt_s);
  Eigen::Matrix2d m;
  m << phi_v(n - 1, 0), phi_v(n - 1, 1), phi_d(n - 1, 0), phi_d(n - 1, 1);
  const Eigen::Matrix2d inv = m.inverse();
  const TimeSignals v = integrate(a, dt_s);
  const TimeSignals d = integrate(v, dt_s);
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    const Eigen::Vector2d coeff = inv * Eigen::Vector2d(v(n - 1, c), d(n - 1, c));
    a.col(c) -= phi * coeff;
  }
}

}  // namespace shake::control
