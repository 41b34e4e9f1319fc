#include "control/signal/taper.hpp"

#include <algorithm>

#include "control/signal/window.hpp"

namespace shake::control {

void cosine_taper(TimeSignals& x, Eigen::Index ramp_samples) {
  const Eigen::Index n = x.rows();
  const Eigen::Index r = std::min(ramp_samples, n / 2);
  for (Eigen::Index t = 0; t < r; ++t) {
    // Sample t of the ramp sits at (t + 0.5) / r so both ends are treated alike.
    const double g = cosine_ramp((static_cast<double>(t) + 0.5) / static_cast<double>(r));
    x.row(t) *= g;
    x.row(n - 1 - t) *= g;
  }
}

TimeSignals pad_quiet(const TimeSignals& x, Eigen::Index lead, Eigen::Index tail) {
  TimeSignals out = TimeSignals::Zero(x.rows() + lead + tail, x.cols());
  out.middleRows(lead, x.rows()) = x;
  return out;
}

Eigen::Index fast_fft_length(Eigen::Index n) {
  for (Eigen::Index m = std::max<Eigen::Index>(n, 2);; ++m) {
    Eigen::Index r = m;
    for (const Eigen::Index p : {2, 3, 5})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

}  // namespace shake::control
