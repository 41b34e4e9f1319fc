#include "control/signal/welch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/signal/fft.hpp"
#include "control/signal/window.hpp"

namespace shake::control {
namespace {

Eigen::Index hop_of(const WelchOptions& o) {
  const auto hop =
      static_cast<Eigen::Index>(std::lround(static_cast<double>(o.segment) * (1.0 - o.overlap)));
  return hop < 1 ? 1 : hop;
}

void check(Eigen::Index n, double fs_hz, const WelchOptions& o) {
  if (o.segment < 8) throw std::invalid_argument("Welch: segment must be at least 8 samples");
  if (!(o.overlap >= 0.0 && o.overlap <= 0.95))
    throw std::invalid_argument("Welch: overlap must be within [0, 0.95]");
  if (!(fs_hz > 0.0)) throw std::invalid_argument("Welch: fs must be positive");
  if (n < o.segment) {
    throw std::invalid_argument("Welch: record of " + std::to_string(n) +
                                " samples is shorter than one segment (" +
                                std::to_string(o.segment) + ")");
  }
}

/// Every segment's windowed spectrum, line-major: line k of segment s is column k * K + s, so
/// that the K spectra of one line are one contiguous m x K block.
Eigen::MatrixXcd segment_spectra(const TimeSignals& z, const WelchOptions& o, Eigen::Index count) {
  const Eigen::Index L = o.segment, m = z.cols(), lines = L / 2 + 1, hop = hop_of(o);
  const Eigen::VectorXd w = hann_window(L);
  RealFft fft(L, m);
  TimeSignals seg(L, m);
  Spectra Z(m, lines);
  Eigen::MatrixXcd all(m, lines * count);
  for (Eigen::Index s = 0; s < count; ++s) {
    seg = z.middleRows(s * hop, L).array().colwise() * w.array();
    fft.forward(seg, Z);
    for (Eigen::Index k = 0; k < lines; ++k) all.col(k * count + s) = Z.col(k);
  }
  return all;
}

double density_scale(const WelchOptions& o, double fs_hz, Eigen::Index count) {
  const double w2 = 0.375 * static_cast<double>(o.segment);  // sum of Hann^2 (periodic)
  return 1.0 / (static_cast<double>(count) * fs_hz * w2);
}

double one_sided(Eigen::Index k, Eigen::Index L) {
  return (k == 0 || (L % 2 == 0 && k == L / 2)) ? 1.0 : 2.0;
}

Eigen::VectorXd grid(Eigen::Index L, double fs_hz) {
  Eigen::VectorXd f(L / 2 + 1);
  for (Eigen::Index k = 0; k < f.size(); ++k) f[k] = line_frequency_hz(k, L, fs_hz);
  return f;
}

}  // namespace

Eigen::Index welch_segments(Eigen::Index n, const WelchOptions& options) {
  if (n < options.segment) return 0;
  return (n - options.segment) / hop_of(options) + 1;
}

CrossSpectra welch_cross_spectra(const TimeSignals& z, double fs_hz, const WelchOptions& options) {
  check(z.rows(), fs_hz, options);
  const Eigen::Index L = options.segment, m = z.cols(), lines = L / 2 + 1;
  const Eigen::Index count = welch_segments(z.rows(), options);
  const Eigen::MatrixXcd all = segment_spectra(z, options, count);
  const double scale = density_scale(options, fs_hz, count);
  CrossSpectra out{grid(L, fs_hz), LineMatrices(m, m, lines), count};
  for (Eigen::Index k = 0; k < lines; ++k) {
    const auto block = all.middleCols(k * count, count);
    out.s[k].noalias() = (scale * one_sided(k, L)) * (block * block.adjoint());
  }
  return out;
}

Eigen::MatrixXd welch_psd(const TimeSignals& x, double fs_hz, const WelchOptions& options) {
  check(x.rows(), fs_hz, options);
  const Eigen::Index L = options.segment, lines = L / 2 + 1;
  const Eigen::Index count = welch_segments(x.rows(), options);
  const Eigen::MatrixXcd all = segment_spectra(x, options, count);
  const double scale = density_scale(options, fs_hz, count);
  Eigen::MatrixXd psd(x.cols(), lines);
  for (Eigen::Index k = 0; k < lines; ++k) {
    psd.col(k) =
        (scale * one_sided(k, L)) * all.middleCols(k * count, count).cwiseAbs2().rowwise().sum();
  }
  return psd;
}

}  // namespace shake::control
