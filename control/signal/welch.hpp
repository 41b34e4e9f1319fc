// Welch estimates of auto and cross spectral matrices of multi-channel signals.
//
// The record z (samples x m channels) is cut into segments of L samples overlapping by a
// fraction p (hop = round(L (1 - p))); each segment is Hann-windowed and transformed. With
// Z_s(f) the windowed DFT of segment s, the one-sided spectral density matrix is
//     S(f) = c(f) / (K fs sum w^2) * sum_{s=1..K} Z_s(f) Z_s(f)^H,   c = 1 at DC and Nyquist, else
//     2,
// so S_ij = E[Z_i Z_j^*] (m x m, Hermitian) and sum_f S_ii(f) df equals the mean square of
// channel i (Parseval), df = fs / L.
#pragma once

#include <Eigen/Core>

#include "control/signal/spectra.hpp"

namespace shake::control {

struct WelchOptions {
  Eigen::Index segment = 4096;  ///< L, samples per segment
  double overlap = 0.5;         ///< p, in [0, 0.95]
};

struct CrossSpectra {
  Eigen::VectorXd f_hz;       ///< L/2 + 1 lines, f = k fs / L
  LineMatrices s;             ///< m x m per line, S_ij = E[Z_i Z_j^*], one-sided density
  Eigen::Index segments = 0;  ///< K, segments averaged
};

/// All auto and cross spectra of the columns of z. Throws std::invalid_argument when the record
/// is shorter than one segment or the options are out of range.
CrossSpectra welch_cross_spectra(const TimeSignals& z, double fs_hz, const WelchOptions& options);

/// Auto spectral densities only, channels x lines (units^2 / Hz).
Eigen::MatrixXd welch_psd(const TimeSignals& x, double fs_hz, const WelchOptions& options);

/// Number of segments a record of n samples gives.
Eigen::Index welch_segments(Eigen::Index n, const WelchOptions& options);

}  // namespace shake::control
