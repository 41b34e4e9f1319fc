// Cosine tapers and quiet padding of multi-channel signals (samples x channels).
//
// A taper of r samples multiplies the first and last r samples of every channel by the
// raised-cosine ramp (window.hpp), so a record starts and ends at rest and the circular
// model of the FFT holds; quiet padding adds zero samples before and after.
#pragma once

#include <Eigen/Core>

#include "control/signal/spectra.hpp"

namespace shake::control {

/// Multiplies both ends of every channel by a raised-cosine ramp of `ramp_samples` samples.
void cosine_taper(TimeSignals& x, Eigen::Index ramp_samples);

/// x with `lead` zero samples before and `tail` after.
TimeSignals pad_quiet(const TimeSignals& x, Eigen::Index lead, Eigen::Index tail);

/// Smallest length >= n whose only prime factors are 2, 3 and 5 (fast for FFTW).
Eigen::Index fast_fft_length(Eigen::Index n);

}  // namespace shake::control
