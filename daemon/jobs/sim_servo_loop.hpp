// The servo law on a private simulated rig, tick by tick on the caller's thread (virtual
// time): read -> control -> write, the RT tick's data path without the thread. For tuning,
// response measurements and tests; never used on a real rig.
#pragma once

#include <span>
#include <stdexcept>

#include "control/servo/servo_controller.hpp"
#include "hal/sim_backend.hpp"

namespace shake::daemon {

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
    run(2.0, control::servo::RigCommand{});
  }
  /// pressurise(), then enter Drive at rest and let the fade-in finish.
  void pressurise_and_drive() {
    pressurise();
    servo.start_drive();
    run(rig.servo.arm_ramp_s + 0.2, control::servo::RigCommand{});
  }
  void run(double seconds, const control::servo::RigCommand& cmd) noexcept {
    for (int i = 0; i < static_cast<int>(seconds * rig.fs_hz); ++i) tick(cmd);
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

}  // namespace shake::daemon
