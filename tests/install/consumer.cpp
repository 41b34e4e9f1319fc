// Uses three installed libraries: the rig loader (config), the servo law (servo) and the
// protocol's command table (protocol). Prints what it found; exits 0 when they agree.
#include <cstdio>

#include "config/load.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/protocol/command_table.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto rig = shake::config::load_rig_config_or_throw(argv[1]);
  shake::control::servo::ServoController servo(rig);
  const auto commands = shake::protocol::command_table().size();
  std::printf("rig '%s': %d tables, servo mode %s; protocol: %zu commands\n", rig.name.c_str(),
              servo.tables(), shake::control::servo::mode_name(servo.mode()), commands);
  return servo.tables() == static_cast<int>(rig.tables.size()) && commands > 0 ? 0 : 1;
}
