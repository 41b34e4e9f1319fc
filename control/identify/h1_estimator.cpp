#include "control/identify/h1_estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <stdexcept>

namespace shake::control {

Frf estimate_h1(const TimeSignals& x, const TimeSignals& y, const H1Spec& spec) {
  const Eigen::Index n = x.cols(), m = y.cols();
  if (x.rows() != y.rows()) throw std::invalid_argument("estimate_h1: x and y differ in length");
  if (static_cast<Eigen::Index>(spec.inputs.size()) != n ||
      static_cast<Eigen::Index>(spec.outputs.size()) != m) {
    throw std::invalid_argument("estimate_h1: channel names do not match the signals");
  }
  TimeSignals z(x.rows(), n + m);
  z << x, y;
  const CrossSpectra cs = welch_cross_spectra(z, spec.fs_hz, spec.welch);
  const Eigen::Index lines = cs.f_hz.size();
  Frf frf{spec.outputs,
          spec.inputs,
          spec.fs_hz,
          static_cast<int>(spec.welch.segment),
          spec.band_hz,
          spec.rig,
          cs.f_hz,
          LineMatrices(m, n, lines),
          Eigen::MatrixXd::Zero(m, lines)};
  Eigen::MatrixXcd sxx(n, n), sxy(n, m), hh(n, m);
  for (Eigen::Index k = 0; k < lines; ++k) {
    const auto s = cs.s[k];
    sxx = s.topLeftCorner(n, n);
    sxy = s.topRightCorner(n, m);  // E[X Y^H]
    // A line without drive energy (e.g. far outside the band) has no defined H: leave it 0.
    const double scale = sxx.diagonal().real().maxCoeff();
    if (!(scale > 0.0)) continue;
    Eigen::LDLT<Eigen::MatrixXcd> ldlt(sxx);
    if (ldlt.info() != Eigen::Success) continue;
    hh = ldlt.solve(sxy);  // H^H = Sxx^-1 Sxy
    frf.h[k] = hh.adjoint();
    const Eigen::MatrixXcd explained = frf.h[k] * sxy;  // Syx Sxx^-1 Sxy
    for (Eigen::Index i = 0; i < m; ++i) {
      const double syy = s(n + i, n + i).real();
      frf.coherence(i, k) = syy > 0.0 ? std::clamp(explained(i, i).real() / syy, 0.0, 1.0) : 0.0;
    }
  }
  return frf;
}

}  // namespace shake::control
