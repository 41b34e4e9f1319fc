// Zero-phase band-pass by an FFT band limit with raised-cosine edges.
//
// Each channel is zero-padded to a fast FFT length (padding >= fs / lo_width, so the long
// impulse response of the high-pass edge does not wrap around), transformed, multiplied by
// the real gain
//     G(f) = 1 in [lo, hi],  raised-cosine ramps to 0 at lo - lo_width and at hi + hi_width,
// and transformed back. A real gain has zero phase: no delay, no phase distortion, the same
// as a forward-backward IIR but with an exactly flat pass band. lo = 0 disables the high-pass;
// hi >= fs / 2 disables the low-pass.
#pragma once

#include "control/signal/spectra.hpp"

namespace shake::control {

struct BandPassSpec {
  double lo_hz = 0.1;
  double hi_hz = 20.0;
  double lo_width_hz = -1.0;  ///< high-pass edge width; < 0: lo / 2
  double hi_width_hz = -1.0;  ///< low-pass edge width; < 0: hi / 4
};

/// Effective edge widths of a spec (defaults resolved).
double lo_edge_width(const BandPassSpec& spec);
double hi_edge_width(const BandPassSpec& spec);

/// Band-passes every channel of x (samples x channels) sampled at fs; same shape out.
TimeSignals band_pass(const TimeSignals& x, double fs_hz, const BandPassSpec& spec);

}  // namespace shake::control
