// The servo law on the simulated rig, tick by tick on the test's thread (virtual time):
// read -> control -> write, exactly the RT tick's data path without the thread.
#pragma once

#include <stdexcept>

#include "config/load.hpp"
#include "control/servo/servo_controller.hpp"
#include "hal/sim_backend.hpp"

namespace shake::test {

struct SimServoLoop {
  explicit SimServoLoop(const config::RigConfig& r) : rig(r), servo(rig) {
    if (auto e = backend.configure(rig)) throw std::runtime_error(*e);
    if (auto e = backend.activate()) throw std::runtime_error(*e);
    sensors.actuators = command.actuators = rig.actuator_count();
  }
  /// Supply up to full pressure with the servo holding position (2 s of rig time).
  void pressurise() {
    backend.set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
    servo.arm();
    for (int i = 0; i < static_cast<int>(2 * rig.fs_hz); ++i) tick(control::servo::RigCommand{});
  }
  void tick(const control::servo::RigCommand& cmd) noexcept {
    backend.read(sensors);
    const auto n = static_cast<std::size_t>(command.actuators);
    servo.tick({std::span<const double>(sensors.displacement_m.data(), n),
                std::span<const double>(sensors.pressure_pa.data(), n),
                std::span<const double>(sensors.acceleration_g.data(), n)},
               cmd, std::span<double>(command.valve.data(), n));
    backend.write(command);
  }
  config::RigConfig rig;
  hal::SimBackend backend;
  control::servo::ServoController servo;
  hal::SensorFrame sensors;
  hal::CommandFrame command;
};

inline config::RigConfig shipped_rig(const char* name = "sim.yaml") {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

}  // namespace shake::test
