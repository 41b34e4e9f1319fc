// Linear MIMO "plants" in the frequency domain for the iteration tests: C = H D + d + noise,
// with H one complex n x n matrix per line, d a repeatable disturbance (what a nonlinearity or
// a background vibration looks like to the iteration) and fresh complex Gaussian noise per run.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>
#include <utility>

#include "control/signal/spectra.hpp"

namespace shake::control::iterate::testing {

inline Spectra random_spectra(Eigen::Index n, Eigen::Index lines, std::mt19937_64& rng,
                              double rms = 1.0) {
  std::normal_distribution<double> g(0.0, rms / std::sqrt(2.0));
  Spectra x(n, lines);
  for (Eigen::Index l = 0; l < lines; ++l)
    for (Eigen::Index i = 0; i < n; ++i) x(i, l) = cplx(g(rng), g(rng));
  return x;
}

/// identity + spread * (complex Gaussian entries) per line; spread 0.3 keeps it well conditioned.
inline LineMatrices random_near_identity(Eigen::Index n, Eigen::Index lines, std::mt19937_64& rng,
                                         double spread) {
  LineMatrices m(n, n, lines);
  const Spectra noise = random_spectra(n, n * lines, rng, spread);
  m.data() = noise;
  for (Eigen::Index l = 0; l < lines; ++l) m[l] += Eigen::MatrixXcd::Identity(n, n);
  return m;
}

inline LineMatrices inverse(const LineMatrices& a) {
  LineMatrices inv(a.rows(), a.cols(), a.lines());
  for (Eigen::Index l = 0; l < a.lines(); ++l) inv[l] = a[l].eval().inverse();
  return inv;
}

/// a[l] * b[l] per line.
inline LineMatrices product(const LineMatrices& a, const LineMatrices& b) {
  LineMatrices p(a.rows(), b.cols(), a.lines());
  for (Eigen::Index l = 0; l < a.lines(); ++l) p[l] = a[l] * b[l];
  return p;
}

inline Spectra line_apply(const LineMatrices& a, const Spectra& x) {
  Spectra y(a.rows(), x.cols());
  for (Eigen::Index l = 0; l < x.cols(); ++l) y.col(l) = a[l] * x.col(l);
  return y;
}

struct LinearPlant {
  explicit LinearPlant(LineMatrices h_in) : h(std::move(h_in)) {}
  LineMatrices h;
  Spectra disturbance;     ///< repeatable part of every response; empty for none
  double noise_rms = 0.0;  ///< per channel and line, E|n|^2 = noise_rms^2
  std::mt19937_64 rng{1234};
  int runs = 0;

  Spectra respond(const Spectra& drive) {
    ++runs;
    Spectra c = line_apply(h, drive);
    if (disturbance.size() != 0) c += disturbance;
    if (noise_rms > 0.0) c += random_spectra(c.rows(), c.cols(), rng, noise_rms);
    return c;
  }
  /// The noise floor spectrum the iterator is told about: expected |N| per entry.
  [[nodiscard]] Spectra noise_floor() const {
    return Spectra::Constant(h.rows(), h.lines(), cplx(noise_rms, 0.0));
  }
};

}  // namespace shake::control::iterate::testing
