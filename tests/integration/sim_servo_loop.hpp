// Test helpers for the servo on the simulated rig.
#pragma once

#include "daemon/jobs/sim_servo_loop.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test {

using SimServoLoop = daemon::SimServoLoop;

}  // namespace shake::test
