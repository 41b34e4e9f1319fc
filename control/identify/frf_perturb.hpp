// A deliberately wrong FRF, for robustness tests of the iteration (paper: "large FRF error").
//
// Every element is rotated and scaled over the band with smooth edges:
//     H'(f) = H(f) exp(i w(f) phase) 10^(w(f) gain_db / 20),
// w(f) = 1 inside [lo, hi], raised-cosine ramps to 0 over `edge_hz` outside it, 0 beyond.
// Inside the band the phase error is the full `phase_deg`; outside, H is untouched.
#pragma once

#include <array>

#include "control/identify/frf.hpp"

namespace shake::control {

struct FrfPerturbation {
  double phase_deg = 0.0;
  std::array<double, 2> band_hz{0.1, 20.0};
  double gain_db = 0.0;
  double edge_hz = -1.0;  ///< width of the edge ramps; < 0: 10 % of the band's width
};

Frf perturb_frf(const Frf& frf, const FrfPerturbation& p);

}  // namespace shake::control
