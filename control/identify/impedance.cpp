#include "control/identify/impedance.hpp"

#include <Eigen/SVD>
#include <stdexcept>

namespace shake::control {

LineMatrices regularised_inverse(const LineMatrices& h, double rcond, std::array<double, 2> band_hz,
                                 const Eigen::VectorXd& f_hz) {
  if (f_hz.size() != h.lines()) {
    throw std::invalid_argument("regularised_inverse: one frequency per line needed");
  }
  LineMatrices j(h.cols(), h.rows(), h.lines());
  for (Eigen::Index k = 0; k < h.lines(); ++k) {
    if (f_hz[k] < band_hz[0] || f_hz[k] > band_hz[1]) continue;
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(h[k], Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    if (s.size() == 0 || !(s[0] > 0.0)) continue;
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s[i] >= rcond * s[0]) inv[i] = 1.0 / s[i];
    j[k] = svd.matrixV() * inv.asDiagonal() * svd.matrixU().adjoint();
  }
  return j;
}

}  // namespace shake::control
