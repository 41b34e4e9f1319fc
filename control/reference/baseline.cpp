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

namespace {

/// The clamped drift basis b_k(tau) = tau^3 (1 - tau)^3 L_k(2 tau - 1), n x kDriftTerms.
Eigen::MatrixXd drift_basis(Eigen::Index n) {
  Eigen::MatrixXd b(n, kDriftTerms);
  for (Eigen::Index t = 0; t < n; ++t) {
    const double tau = static_cast<double>(t) / static_cast<double>(n - 1);
    const double x = 2.0 * tau - 1.0, w = std::pow(tau * (1.0 - tau), 3);
    double l0 = 1.0, l1 = x;
    b(t, 0) = w;
    if (kDriftTerms > 1) b(t, 1) = w * x;
    for (int k = 2; k < kDriftTerms; ++k) {
      const double l2 = ((2.0 * k - 1.0) * x * l1 - (k - 1.0) * l0) / k;
      b(t, k) = w * l2;
      l0 = l1, l1 = l2;
    }
  }
  return b;
}

void remove_displacement_drift(TimeSignals& a, double dt_s) {
  const Eigen::Index n = a.rows();
  if (n < 4 * kDriftTerms) return;
  const Eigen::MatrixXd b = drift_basis(n);
  const Eigen::LDLT<Eigen::MatrixXd> normal(b.transpose() * b);
  const TimeSignals d = integrate(integrate(a, dt_s), dt_s);
  const Eigen::MatrixXd p = b * normal.solve(b.transpose() * d);  // n x channels
  // a -= P'' (central differences; P'' is 0 at both ends by construction).
  const double inv_dt2 = 1.0 / (dt_s * dt_s);
  a.middleRows(1, n - 2) -=
      (p.bottomRows(n - 2) - 2.0 * p.middleRows(1, n - 2) + p.topRows(n - 2)) * inv_dt2;
}

}  // namespace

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
  remove_displacement_drift(a, dt_s);
}

}  // namespace shake::control
