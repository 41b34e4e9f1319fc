// The impedance J = H^-1 by an SVD-regularised inverse, zero outside the control band.
//
// Per line, H = U diag(s) V^H and
//     J = V diag(1/s_i for s_i >= rcond * s_max, else 0) U^H,
// the Moore-Penrose inverse of H with its weakest directions (noise, a rank-deficient or
// nearly singular H) discarded rather than amplified. Outside [lo, hi], J = 0: the drive is
// not corrected there. For a non-square H (m outputs x n inputs) J is n x m.
#pragma once

#include <array>

#include "control/signal/spectra.hpp"

namespace shake::control {

LineMatrices regularised_inverse(const LineMatrices& h, double rcond, std::array<double, 2> band_hz,
                                 const Eigen::VectorXd& f_hz);

}  // namespace shake::control
