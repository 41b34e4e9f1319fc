#include "control/tuning/friction_fit.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace shake::control {

FrictionFit fit_friction(const Eigen::VectorXd& stroke_m, const Eigen::VectorXd& velocity_mps,
                         const Eigen::VectorXd& force_n) {
  FrictionFit fit;
  const Eigen::Index n = velocity_mps.size();
  fit.samples = n;
  if (stroke_m.size() != n || force_n.size() != n) {
    fit.unfit = "the stroke, velocity and force records differ in length";
    return fit;
  }
  if (n < 16) {
    fit.unfit = "fewer than 16 samples at a steady speed";
    return fit;
  }
  const bool both_ways = (velocity_mps.array() > 0).any() && (velocity_mps.array() < 0).any();
  const Eigen::ArrayXd speed = velocity_mps.array().abs();
  if (!both_ways) {
    fit.unfit = "samples in one direction only";
    return fit;
  }
  if (speed.maxCoeff() < 1.5 * speed.minCoeff()) {
    fit.unfit = "one speed only: the Coulomb and viscous terms cannot be told apart";
    return fit;
  }
  Eigen::MatrixXd a(n, 4);
  a.col(0).setOnes();
  a.col(1) = stroke_m;
  a.col(2) = velocity_mps.array().sign().matrix();
  a.col(3) = velocity_mps;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) {
    fit.unfit = "the strokes and speeds do not determine the four terms";
    return fit;
  }
  const Eigen::Vector4d p = qr.solve(force_n);
  fit.offset_n = p(0);
  fit.stiffness_npm = p(1);
  fit.coulomb_n = p(2);
  fit.viscous_nspm = p(3);
  fit.residual_rms_n = std::sqrt((a * p - force_n).squaredNorm() / static_cast<double>(n));
  return fit;
}

}  // namespace shake::control
