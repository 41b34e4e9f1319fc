// `set PATH VALUE`: one servo gain or limit, validated like the configuration file, applied
// to a copy of the rig configuration off the RT thread. The servo gains of the copy are then
// swapped into the servo thread between two ticks (RigSession::set_gains); limits apply to
// the pre-run checks of the next run.
//
//   servo.gains.<x|y|z|roll|pitch|yaw>.<kp|kv|ka|ff_v|ff_a>   [0, servo.gain_max.<kind>]
//   servo.force_balance_gain [0, 1]   servo.valve_limit (0, 1]   servo.arm_ramp_s [0, 60]
//   limits.displacement_m.<x|y|z> (0, 2]   limits.velocity_mps.<x|y|z> (0, 10]
//   limits.acceleration_g.<x|y|z> (0, 50]  limits.rotation_rad (0, 1]
//   limits.valve_command (0, 1]
#pragma once

#include <optional>
#include <string>

#include "config/rig_config.hpp"

namespace shake::daemon {

struct SettingChange {
  bool servo = false;  ///< a servo gain (swap into the RT thread) or a limit
  double old_value = 0;
  std::string error;  ///< set when the path or value is refused; nothing changed then
};

/// Applies `path = value` to `rig` when both are valid.
SettingChange apply_setting(config::RigConfig& rig, const std::string& path, double value);

}  // namespace shake::daemon
