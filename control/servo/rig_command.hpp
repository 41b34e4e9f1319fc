// The DOF-space command of all tables for one servo tick.
//
// A drive is played as displacement q with its velocity v and acceleration a per DOF (x y z
// roll pitch yaw). The derivatives are computed off the RT path from the whole drive buffer
// (central differences, no lag), so the feed-forward of the servo costs nothing per tick.
#pragma once

#include <array>

#include "control/servo/table_kinematics.hpp"

namespace shake::control::servo {

struct TableCommand {
  Vector6 q = Vector6::Zero();  ///< m, rad
  Vector6 v = Vector6::Zero();  ///< m/s, rad/s
  Vector6 a = Vector6::Zero();  ///< m/s^2, rad/s^2
};

using RigCommand = std::array<TableCommand, kMaxTables>;

}  // namespace shake::control::servo
