// What would make a reference fit the table, said so that following it exactly fits.
//
// Two ways, each checked by building the reference again as the operator would:
//   - one amplitude scale for every channel (the ratios between the components of a record
//     are kept), with a margin, rounded down to the digits printed;
//   - the lowest high-pass corner that fits at the current amplitude (when the stroke or the
//     velocity binds and the accelerations fit): the record conditioned again with that
//     corner (the filter, taper and baseline correction all change with it: band-passing the
//     conditioned record once more, as before, advised 1.5-2x too high), found by bisection
//     and rounded up to the printed 0.01 Hz.
// With the rig's noise floor measured, the scale that would put a channel within it (a
// Chi-Chi record scaled to fit left Z at 0.0038 g RMS against 0.0004 g of noise: no method
// reaches 10 % there) is said so, and the high-pass, which keeps the amplitude, comes first.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/reference/motion_check.hpp"
#include "control/reference/noise_check.hpp"
#include "control/reference/reference.hpp"

namespace shake::control {

/// Builds the reference with a band (what `reference build --band LO:HI` does).
using ReferenceBuilder = std::function<Reference(std::array<double, 2> band_hz)>;

struct FitAdvice {
  double amplitude_scale = 1.0;  ///< every channel times this fits (< 1 when advised)
  double margin = 0.0;           ///< the scale leaves this share of the tightest limit free
  double high_pass_hz = 0.0;     ///< the lowest corner that fits; 0 when none does / applies
  double high_band_hz = 0.0;     ///< the band's upper edge kept with it
  /// With a measured noise floor: the channels the amplitude scale would put within it, each
  /// "Z1 (10.5 %)" with the relative RMSE the noise alone would leave; the high-pass (which
  /// keeps the amplitude) is then advised first.
  std::vector<std::string> scale_into_noise;
  /// "fits with every channel scaled by 0.62 (--amplitude-scale 0.62, 5 % margin) or a
  /// high-pass at 0.23 Hz (--band 0.23:20)".
  [[nodiscard]] std::string report() const;
};

/// Advice for a reference whose check `check` fails (built by `build` at `band_hz`);
/// `margin` in [0, 0.5). `noise` (may be null): the reference's channels against the rig's
/// measured noise floor (noise_check.hpp), for options that keep every channel above it.
FitAdvice advise_fit(const MotionCheck& check, const config::RigConfig& rig,
                     const ReferenceBuilder& build, std::array<double, 2> band_hz,
                     double margin = 0.05, const std::vector<ChannelNoise>* noise = nullptr);

}  // namespace shake::control
