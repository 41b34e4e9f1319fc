#include "control/signal/band_pass.hpp"

#include <algorithm>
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
  // An edge rings for about 1 / its width seconds: pad for the high-pass edge (at least the
  // record itself for a sharp one, which rings for ever), or the low-pass edge if it is the
  // narrower (the tracking error's, 1 % of the band's top).
  const double lo_ring_s = lo_w > 0.0 ? 1.0 / lo_w : static_cast<double>(x.rows()) / fs_hz;
  const double hi_ring_s = hi_w > 0.0 && spec.hi_hz < 0.5 * fs_hz ? 1.0 / hi_w : 0.0;
  const double ring_s = std::max(lo_ring_s, hi_ring_s);
  const auto pad = static_cast<Eigen::Index>(std::ceil(ring_s * fs_hz));
  const Eigen::Index n = fast_fft_length(x.rows() + pad);
  // One single-channel plan reused per column: contiguous spectra, cache-friendly.
  RealFft fft(n, 1);
  Eigen::VectorXd gain(fft.lines());
  const bool no_high_pass = spec.lo_hz <= 0.0;
  const bool no_low_pass = spec.hi_hz >= 0.5 * fs_hz;
  for (Eigen::Index k = 0; k < gain.size(); ++k) {
    gain[k] = band_gain(line_frequency_hz(k, n, fs_hz), no_high_pass ? -1.0 : spec.lo_hz,
                        no_low_pass ? 1e300 : spec.hi_hz, no_high_pass ? 0.0 : lo_w,
                        no_low_pass ? 0.0 : hi_w);
  }
  TimeSignals column = TimeSignals::Zero(n, 1), out(x.rows(), x.cols());
  Spectra X;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    column.topRows(x.rows()) = x.col(c);
    column.bottomRows(n - x.rows()).setZero();
    fft.forward(column, X);
    X.row(0).array() *= gain.transpose().array();
    fft.inverse(X, column);
    out.col(c) = column.topRows(x.rows());
  }
  return out;
}

}  // namespace shake::control
