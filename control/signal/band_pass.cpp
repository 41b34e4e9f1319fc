#include "control/signal/band_pass.hpp"

#include <cmath>
#include <stdexcept>

#include "control/signal/fft.hpp"
#include "control/signal/taper.hpp"
#include "control/signal/window.hpp"

namespace shake::control {

double lo_edge_width(const BandPassSpec& spec) {
  return spec.lo_width_hz < 0.0 ? 0.5 * spec.lo_hz : spec.lo_width_hz;
}

double hi_edge_width(const BandPassSpec& spec) {
  return spec.hi_width_hz < 0.0 ? 0.25 * spec.hi_hz : spec.hi_width_hz;
}

TimeSignals band_pass(const TimeSignals& x, double fs_hz, const BandPassSpec& spec) {
  if (!(fs_hz > 0.0) || spec.lo_hz < 0.0 || !(spec.hi_hz > spec.lo_hz)) {
    throw std::invalid_argument("band_pass: need fs > 0 and 0 <= lo < hi");
  }
  if (x.rows() == 0) return x;
  const double lo_w = lo_edge_width(spec), hi_w = hi_edge_width(spec);
  // The high-pass edge rings for about 1 / lo_width seconds; pad that much (and at least the
  // record itself for a sharp edge, which rings for ever).
  const double ring_s = lo_w > 0.0 ? 1.0 / lo_w : static_cast<double>(x.rows()) / fs_hz;
  const auto pad = static_cast<Eigen::Index>(std::ceil(ring_s * fs_hz));
  const Eigen::Index n = fast_fft_length(x.rows() + pad);
  RealFft fft(n, x.cols());
  TimeSignals padded = TimeSignals::Zero(n, x.cols());
  padded.topRows(x.rows()) = x;
  Spectra X;
  fft.forward(padded, X);
  for (Eigen::Index k = 0; k < X.cols(); ++k) {
    const double f = line_frequency_hz(k, n, fs_hz);
    const bool no_high_pass = spec.lo_hz <= 0.0;
    const bool no_low_pass = spec.hi_hz >= 0.5 * fs_hz;
    const double g =
        band_gain(f, no_high_pass ? -1.0 : spec.lo_hz, no_low_pass ? 1e300 : spec.hi_hz,
                  no_high_pass ? 0.0 : lo_w, no_low_pass ? 0.0 : hi_w);
    X.col(k) *= g;
  }
  fft.inverse(X, padded);
  return padded.topRows(x.rows());
}

}  // namespace shake::control
