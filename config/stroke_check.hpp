// Does every actuator's stroke cover the displacement limits? A drive within the limits must
// never reach an end stop: along an actuator of line of action u the table can move
// |u_x| d_x + |u_y| d_y + |u_z| d_z, which must stay within half the stroke.
#pragma once

#include <vector>

#include "config/rig_config.hpp"

namespace shake::config {

struct StrokeConflict {
  int table = 0;
  int actuator = 0;  ///< index within the table
  double half_stroke_m = 0.0;
  double limit_m = 0.0;  ///< displacement limit along the actuator
};

/// Every actuator whose half stroke is less than the displacement limit along it.
std::vector<StrokeConflict> stroke_conflicts(const RigConfig& rig);

}  // namespace shake::config
