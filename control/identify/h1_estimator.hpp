// MIMO H1 estimator with multiple coherence (ALGORITHM.md, Eq. 1).
//
// From the Welch spectral matrices of drives x (n inputs) and responses y (m outputs):
//     Sxx = E[X X^H] (n x n),  Syx = E[Y X^H] (m x n),  Syy = E[Y Y^H] (m x m)
//     H1  = Syx Sxx^-1                     (solved as H1^H = Sxx^-1 Sxy, Sxx Hermitian)
//     g2_i = (Syx Sxx^-1 Sxy)_ii / Syy_ii   multiple coherence of output i, in [0, 1]
// H1 is unbiased by noise on the outputs; noise lowers g2 instead. The drives must be
// mutually uncorrelated enough for Sxx to be well conditioned in the band.
#pragma once

#include <string>
#include <vector>

#include "control/identify/frf.hpp"
#include "control/signal/welch.hpp"

namespace shake::control {

struct H1Spec {
  std::vector<std::string> inputs;   ///< drive names, one per column of x
  std::vector<std::string> outputs;  ///< response names, one per column of y
  double fs_hz = 1000.0;
  WelchOptions welch;
  std::array<double, 2> band_hz{0.1, 20.0};  ///< recorded as metadata
  std::string rig;                           ///< recorded as metadata
};

/// H1 and multiple coherence from a drive record x (samples x n) and its response y
/// (samples x m). Throws std::invalid_argument on mismatched shapes or names.
Frf estimate_h1(const TimeSignals& x, const TimeSignals& y, const H1Spec& spec);

}  // namespace shake::control
