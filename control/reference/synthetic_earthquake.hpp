// A seeded synthetic earthquake: the embedded default reference of the demo.
//
// Per direction (x, y, z) a stationary ground acceleration with the Kanai-Tajimi spectrum and
// the Clough-Penzien high-pass,
//     S(w) = S0 (wg^4 + 4 zg^2 wg^2 w^2) / ((wg^2 - w^2)^2 + 4 zg^2 wg^2 w^2)
//              * w^4 / ((wf^2 - w^2)^2 + 4 zf^2 wf^2 w^2),
// drawn as Gaussian noise shaped in the frequency domain, is multiplied by a Jennings
// envelope (t/t1)^2 up to t1, 1 up to t2, exp(-c (t - t2)) after, c = -ln(0.05)/(T - t2), so
// it decays to 5 % at the end. Table 2 feels the same motion as table 1, later by the wave-
// passage delay. The six channels are then conditioned (conditioning.hpp: band-pass, taper,
// quiet lead-in/out, baseline correction) and scaled to the target peaks, horizontal and
// vertical (the vertical by `vertical_ratio`).
#pragma once

#include <cstdint>

#include "control/reference/reference.hpp"

namespace shake::control {

struct SyntheticSpec {
  double fs_hz = 1000.0;
  double duration_s = 20.0;           ///< strong-motion record, before the lead-in/out
  double peak_g = 0.4;                ///< horizontal target peak
  double vertical_ratio = 2.0 / 3.0;  ///< vertical peak / horizontal peak
  std::array<double, 2> band_hz{0.1, 20.0};
  double ground_hz = 2.5, ground_damping = 0.6;        ///< Kanai-Tajimi, horizontal
  double vertical_ground_hz = 5.0;                     ///< Kanai-Tajimi, vertical
  double high_pass_hz = 0.6, high_pass_damping = 0.7;  ///< Clough-Penzien
  double rise_s = 2.0, strong_until_s = 10.0;          ///< Jennings envelope t1, t2
  double wave_passage_delay_s = 0.1;                   ///< table 2 lags table 1
  double taper_s = 0.5;
  double lead_s = 1.5;  ///< quiet before and after (>= 1 s)
};

/// Channels X1 Y1 Z1 X2 Y2 Z2, accelerations in g at fs.
Reference synthetic_earthquake(const SyntheticSpec& spec, std::uint64_t seed);

}  // namespace shake::control
