// Does a reference fit the table? Stroke, velocity and acceleration by integration.
//
// For each channel (a table translation, limits by its axis from rig.limits):
//     v(t) = int a g dt,  d(t) = int v dt     (trapezoidal, from rest)
// and the peaks |a|, |v|, |d| against the limits. When a channel does not fit, the check
// says by how much, and what would fit:
//   - a lower peak: everything is linear in the amplitude, so peak / max(ratio) fits;
//   - a higher high-pass (when the stroke or the velocity binds): the lowest high-pass
//     corner, found by bisection on the band-passed record, whose peaks fit at the current
//     amplitude (the stroke of a record lives in its lowest frequencies).
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/reference/reference.hpp"

namespace shake::control {

struct ChannelFit {
  std::string channel;
  double peak_g = 0.0, peak_velocity_mps = 0.0, peak_displacement_m = 0.0;
  double limit_g = 0.0, limit_velocity_mps = 0.0, limit_displacement_m = 0.0;
  double worst_ratio = 0.0;           ///< max(peak / limit) over the three; <= 1 fits
  double fitting_peak_g = 0.0;        ///< peak that would fit (only meaningful when ratio > 1)
  double fitting_high_pass_hz = 0.0;  ///< high-pass that would fit; 0 when none found / needed
  [[nodiscard]] bool fits() const { return worst_ratio <= 1.0; }
};

struct MotionCheck {
  std::vector<ChannelFit> channels;
  [[nodiscard]] bool fits() const;
  /// One line per channel: peaks against limits, and for a misfit by how much and what fits.
  [[nodiscard]] std::string report() const;
};

/// Checks `reference` (channels must be among rig.channels) against rig.limits. `band_hz`
/// is the band it was conditioned to (the start of the high-pass search).
MotionCheck check_motion(const Reference& reference, const config::RigConfig& rig,
                         std::array<double, 2> band_hz);

}  // namespace shake::control
