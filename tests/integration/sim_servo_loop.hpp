// Test helpers for the servo on the simulated rig.
#pragma once

#include "config/load.hpp"
#include "daemon/jobs/sim_servo_loop.hpp"

namespace shake::test {

using SimServoLoop = daemon::SimServoLoop;

inline config::RigConfig shipped_rig(const char* name = "sim.yaml") {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

}  // namespace shake::test
