// The FRF on another frequency grid: from the Welch grid (L points) to a run's (N points).
//
// Real and imaginary parts are interpolated linearly between the two neighbouring Welch
// lines (the Welch grid is fine against the rig's resonances: 0.24 Hz at L = 4096, 1 kHz);
// beyond the last Welch line the last value is held. Run line l sits at f = l fs / N.
#pragma once

#include "control/identify/frf.hpp"

namespace shake::control {

/// Lines of `values` (on grid `from_hz`, increasing) interpolated at the frequencies `to_hz`.
LineMatrices interpolate_lines(const LineMatrices& values, const Eigen::VectorXd& from_hz,
                               const Eigen::VectorXd& to_hz);

/// The grid of an n-sample real FFT at fs: n/2 + 1 lines.
Eigen::VectorXd run_grid(Eigen::Index n_samples, double fs_hz);

/// H on the grid of an n-sample run at fs (lines = n/2 + 1).
LineMatrices interpolate_frf(const Frf& frf, Eigen::Index n_samples, double fs_hz);

/// Multiple coherence on the same grid (outputs x lines).
Eigen::MatrixXd interpolate_coherence(const Frf& frf, Eigen::Index n_samples, double fs_hz);

}  // namespace shake::control
