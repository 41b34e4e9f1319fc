// Band-limited resampling by windowed-sinc interpolation, for any rate ratio.
//
// Output sample j at time t_j = j / fs_out is
//     y(t_j) = sum_i x_i h(t_j - i / fs_in) / sum_i h(t_j - i / fs_in),
//     h(tau) = sinc(2 fc tau) kaiser(tau / T),   fc = cutoff * min(fs_in, fs_out) / 2,
// with the Kaiser window (shape beta) spanning +-T = +-zero_crossings / (2 fc). The cutoff
// below both Nyquist rates makes it an anti-alias filter when decimating and an ideal
// interpolator when the rate goes up; the normalisation by the sum of the weights (taken over
// the full, not the truncated, support) gives unit gain at DC. Samples outside the record
// count as zero. The kernel is tabulated once per call and linearly interpolated.
#pragma once

#include "control/signal/spectra.hpp"

namespace shake::control {

struct ResampleOptions {
  int zero_crossings = 24;  ///< half-length of the kernel, in zero crossings of the sinc
  double cutoff = 0.9;      ///< fraction of the lower Nyquist rate kept
  double beta = 8.0;        ///< Kaiser shape (8: ~80 dB stop band)
};

/// Number of output samples covering the same span: floor((n - 1) fs_out / fs_in) + 1.
Eigen::Index resampled_length(Eigen::Index n, double fs_in_hz, double fs_out_hz);

/// Resamples every channel of x (samples x channels) from fs_in to fs_out.
TimeSignals resample(const TimeSignals& x, double fs_in_hz, double fs_out_hz,
                     const ResampleOptions& options = {});

}  // namespace shake::control
