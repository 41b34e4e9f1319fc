#include "control/identify/frf_perturb.hpp"

#include <cmath>
#include <numbers>

#include "control/signal/window.hpp"

namespace shake::control {

Frf perturb_frf(const Frf& frf, const FrfPerturbation& p) {
  Frf out = frf;
  const double edge = p.edge_hz < 0.0 ? 0.1 * (p.band_hz[1] - p.band_hz[0]) : p.edge_hz;
  const double lo_edge = std::min(edge, p.band_hz[0]);  // never ramp below 0 Hz
  for (Eigen::Index k = 0; k < out.f_hz.size(); ++k) {
    const double w = band_gain(out.f_hz[k], p.band_hz[0], p.band_hz[1], lo_edge, edge);
    if (w == 0.0) continue;
    const cplx factor = std::polar(std::pow(10.0, w * p.gain_db / 20.0),
                                   w * p.phase_deg * std::numbers::pi / 180.0);
    out.h[k] *= factor;
  }
  return out;
}

}  // namespace shake::control
