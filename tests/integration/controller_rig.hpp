// One of the station's controllers ticked on the test thread over a private simulated rig,
// without the station: the servo law it steers, the safety supervisor it reads (and which
// judges each tick, as in the station: the open-loop controller ends its offset on the
// monitor's force fight), the frames, and the tick's data path
//   read -> controller -> safety -> write -> track -> record.
// No command ring, no requests, no sample ring, no status: what a controller does each tick.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "control/servo/servo_controller.hpp"
#include "daemon/station/drive_hold_controller.hpp"
#include "daemon/station/open_loop_controller.hpp"
#include "daemon/station/safety_supervisor.hpp"
#include "hal/sim_backend.hpp"

namespace shake::test {

class ControllerRig {
 public:
  explicit ControllerRig(const config::RigConfig& rig) : rig_(rig), law_(rig_), safety_(rig_) {
    if (auto e = backend_.configure(rig_)) throw std::runtime_error(*e);
    if (auto e = backend_.activate()) throw std::runtime_error(*e);
    command_.actuators = rig_.actuator_count();
  }

  // The parts of a tick, in the station's order (each allocation-free).
  /// read -> `controller.tick`: this tick's valve commands in valve().
  template <class Controller>
  void compute(Controller& controller) noexcept {
    backend_.read(sensors_);
    controller.tick(view(), valve());
  }
  /// The safety supervisor on this tick's readings; an action it latched goes to `take` (the
  /// controller in charge), and a law now off nulls the valves in this tick.
  template <class Take>
  void judge(Take&& take) noexcept {
    const auto n = static_cast<std::size_t>(rig_.actuator_count());
    control::safety::Readings r;
    r.displacement_m = std::span<const double>(sensors_.displacement_m.data(), n);
    r.pressure_pa = std::span<const double>(sensors_.pressure_pa.data(), n);
    r.acceleration_g = std::span<const double>(sensors_.acceleration_g.data(), n);
    r.valve = std::span<const double>(applied_.data(), n);
    r.supply_pa = sensors_.supply_pressure_pa;
    r.supply_target_pa = backend_.supply_pressure_target();
    r.estop_active = sensors_.estop_active;
    r.supply_ok = sensors_.supply_ok;
    if (const auto action = safety_.check(r, law_, ticks_, sensors_.time_s)) take(*action);
    if (law_.mode() == control::servo::ServoMode::Off) {
      const auto v = valve();
      std::fill(v.begin(), v.end(), 0.0);
    }
  }
  /// valve() to the valves.
  void write() noexcept {
    backend_.write(command_);
    const auto v = valve();
    std::copy(v.begin(), v.end(), applied_.begin());
  }
  /// The supervisor follows a latched fault; the tick is over.
  void track() noexcept {
    safety_.track(valve(), ticks_, {});
    ++ticks_;
  }

  /// compute -> judge -> write -> track with `controller` in charge.
  template <class Controller>
  void tick(Controller& controller) noexcept {
    compute(controller);
    judge([&](config::TripAction a) { controller.trip(a); });
    write();
    track();
  }
  /// The drive/hold controller's record() of this tick, as the station calls it.
  void record(daemon::DriveHoldController& c) noexcept {
    c.record(view(), valve(), sensors_.supply_pressure_pa);
  }
  /// A whole tick of the drive/hold controller: tick(), then its record().
  void step(daemon::DriveHoldController& c) noexcept {
    tick(c);
    record(c);
  }
  /// A whole tick of the open-loop controller: tick(), then its record() of that tick.
  void step(daemon::OpenLoopController& c) noexcept {
    const std::uint64_t t = ticks_;
    tick(c);
    c.record(t, sensors_);
  }
  /// A whole tick as the station switches: the open-loop controller in charge while the law
  /// is in OpenLoop, else the drive/hold controller; then the records of both.
  void step(daemon::DriveHoldController& drive, daemon::OpenLoopController& open) noexcept {
    const std::uint64_t t = ticks_;
    if (open_loop()) {
      compute(open);
    } else {
      compute(drive);
    }
    judge([&](config::TripAction a) {
      if (open_loop()) {
        open.trip(a);
      } else {
        drive.trip(a);
      }
    });
    write();
    track();
    record(drive);
    open.record(t, sensors_);
  }
  /// `seconds` of whole ticks of `controller`.
  template <class Controller>
  void run(Controller& controller, double seconds) noexcept {
    const auto n = std::lround(seconds * rig_.fs_hz);
    for (long i = 0; i < n; ++i) step(controller);
  }

  [[nodiscard]] control::servo::SensorView view() const noexcept {
    const auto n = static_cast<std::size_t>(rig_.actuator_count());
    return {std::span<const double>(sensors_.displacement_m.data(), n),
            std::span<const double>(sensors_.pressure_pa.data(), n),
            std::span<const double>(sensors_.acceleration_g.data(), n)};
  }
  [[nodiscard]] std::span<double> valve() noexcept {
    return {command_.valve.data(), static_cast<std::size_t>(rig_.actuator_count())};
  }
  [[nodiscard]] bool open_loop() const noexcept {
    return law_.mode() == control::servo::ServoMode::OpenLoop;
  }

  const config::RigConfig& rig() const { return rig_; }
  control::servo::ServoController& law() { return law_; }
  daemon::SafetySupervisor& safety() { return safety_; }
  hal::SimBackend& backend() { return backend_; }
  [[nodiscard]] const hal::SensorFrame& sensors() const { return sensors_; }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_; }

 private:
  config::RigConfig rig_;
  hal::SimBackend backend_;
  control::servo::ServoController law_;
  daemon::SafetySupervisor safety_;
  hal::SensorFrame sensors_{};
  hal::CommandFrame command_{};
  std::array<double, hal::kMaxActuators> applied_{};  ///< the valve commands written last tick
  std::uint64_t ticks_ = 0;
};

}  // namespace shake::test
