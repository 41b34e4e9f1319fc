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
    const double x = 2.0 * tau - 1.0, q = tau * (1.0 - tau), w = q * q * q;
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
  // b' d accumulated while d streams by: the displacement itself is never stored.
  Eigen::MatrixXd btd = Eigen::MatrixXd::Zero(kDriftTerms, a.cols());
  for_each_integral(a, dt_s, [&](Eigen::Index t, const auto&, const auto& d) {
    btd.noalias() += b.row(t).transpose() * d;
  });
  const Eigen::MatrixXd coeff = normal.solve(btd);  // kDriftTerms x channels
  // a -= P'' with P = b coeff, by central differences of b (P'' is 0 at both ends).
  const double inv_dt2 = 1.0 / (dt_s * dt_s);
  const Eigen::MatrixXd b2 =
      (b.bottomRows(n - 2) - 2.0 * b.middleRows(1, n - 2) + b.topRows(n - 2)) * inv_dt2;
  a.middleRows(1, n - 2).noalias() -= b2 * coeff;
}

/// v(T) and d(T) of every column (rows 0 and 1).
Eigen::MatrixXd end_values(const TimeSignals& a, double dt_s) {
  Eigen::MatrixXd ends(2, a.cols());
  const Eigen::Index last = a.rows() - 1;
  for_each_integral(a, dt_s, [&](Eigen::Index t, const auto& v, const auto& d) {
    if (t == last) ends << v, d;
  });
  return ends;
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
  const Eigen::MatrixXd phi_ends = end_values(phi, dt_s);  // [v; d] x [phi0, phi1]
  const Eigen::Matrix2d inv = Eigen::Matrix2d(phi_ends).inverse();
  const Eigen::MatrixXd coeff = inv * end_values(a, dt_s);  // 2 x channels
  a.noalias() -= phi * coeff;
  remove_displacement_drift(a, dt_s);
}

}  // namespace shake::control
