// Does a reference fit the table? Stroke, velocity and acceleration by integration.
//
// For each channel (a table translation, limits by its axis from rig.limits):
//     v(t) = int a g dt,  d(t) = int v dt     (trapezoidal, from rest)
// and the peaks |a|, |v|, |d| against the limits. A rotation's channel is in rad/s^2 and is
// integrated as it is; its limit is the angle, limits.rotation_rad (the rig states no angular
// rate or acceleration limit, and its limits.valve_command check bounds them). When a channel does
// not fit, the check says by how much; what would fit is fit_advice.hpp's.
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/reference/reference.hpp"

namespace shake::control {

struct ChannelFit {
  std::string channel;
  bool rotation = false;  ///< then the fields are in rad/s^2, rad/s, rad (velocity unlimited)
  double peak_g = 0.0, peak_velocity_mps = 0.0, peak_displacement_m = 0.0;
  double limit_g = 0.0, limit_velocity_mps = 0.0, limit_displacement_m = 0.0;
  double worst_ratio = 0.0;  ///< max(peak / limit) over the three; <= 1 fits
  [[nodiscard]] bool fits() const { return worst_ratio <= 1.0; }
};

struct MotionCheck {
  std::vector<ChannelFit> channels;
  [[nodiscard]] bool fits() const;
  /// One line per channel: peaks against limits, and for a misfit by how much.
  [[nodiscard]] std::string report() const;
};

/// Checks `reference` (channels must be among rig.channels) against rig.limits.
MotionCheck check_motion(const Reference& reference, const config::RigConfig& rig);

}  // namespace shake::control
