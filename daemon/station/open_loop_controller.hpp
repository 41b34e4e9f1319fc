// The open-loop valve-test controller of the servo station (commissioning's `valve`): one
// valve at a small offset between 20 ms fades, every other valve at null, no loop closed; and
// the record of how that valve's actuator answered (OpenLoopRecord). In charge while the servo
// mode is OpenLoop.
//
// The valve outputs are the law's OpenLoop mode (control/servo/servo_controller.hpp: the
// station's one ServoController, shared with the drive/hold controller), which keeps its
// estimator running, so that the pose is known when the test ends and the law holds there.
// What this controller adds: the refusals, the record (the actuator's LVDT and load pressure
// at the start and at the last open-loop tick, the largest force fight), the end of the
// offset before anything trips, and the outcome.
//
// Each tick (RT thread; noexcept, no allocation, no syscall):
//   tick(sensors, valve)  the law's tick in OpenLoop: the offset (faded) on the one valve,
//                         exactly 0 on every other
//   record(tick, sensors) after the safety supervisor and the write, while an offset is in
//                         progress: its readings; it fades out early once the force fight of
//                         its table or the actuator's load pressure is half way to tripping
//                         (the polarity reads clearly by then; Ended::ForceFight/LoadPressure);
//                         in the tick the law has left OpenLoop, its outcome: Completed,
//                         Stopped, Aborted (an abort's ramp, Disarm, hydraulics off) or
//                         Faulted (a fault latched)
// Switching (the station's commands and requests, at the start of a tick; trips in the tick):
//   start(c, tick)        Hold or Off, no fault -> OpenLoop (the valves go from the hold's
//                         commands or null to the offset's fade-in from 0); Refused otherwise.
//                         It ends back in the mode it came from: Hold at the pose measured
//                         then (the table has moved; pulling it back is not what was asked),
//                         or Off
//   refuse(c, tick, why)  a record for an offset the station refuses itself (a stale ticket:
//                         Aborted or Stopped; a run playing: Refused)
//   stop()                the offset fades out now (a stop), then the law holds
//   abort()               the last valve commands ramp to null (the law's Abort, then Off)
//   disarm()              valves null at once
//   trip(action)          stop: the offset fades out; abort, hydraulics off: null at once
// State: the last record (published whole; `serial` counts the offsets asked for), whether
// an offset is in progress, how it is being ended (stopped, cut), the force fight when it
// began, and the table of the valve under test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "config/rig_config.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/station/safety_supervisor.hpp"
#include "daemon/station/station_types.hpp"
#include "hal/frames.hpp"

namespace shake::daemon {

class OpenLoopController {
 public:
  /// Non-RT. `rig`, `law` and `safety` outlive the controller (the station owns them).
  OpenLoopController(const config::RigConfig& rig, control::servo::ServoController& law,
                     const SafetySupervisor& safety);
  OpenLoopController(const OpenLoopController&) = delete;
  OpenLoopController& operator=(const OpenLoopController&) = delete;

  // --- RT thread: noexcept, no allocation ------------------------------------------------
  /// An OpenLoop command (its actuator, offset and ticks) the station does not refuse itself.
  void start(const StationCommand& c, std::uint64_t tick) noexcept;
  void refuse(const StationCommand& c, std::uint64_t tick, OpenLoopRecord::Outcome why) noexcept;
  void stop() noexcept;
  void abort() noexcept;
  void disarm() noexcept;
  void trip(config::TripAction action) noexcept;

  void tick(const control::servo::SensorView& sensors, std::span<double> valve) noexcept;
  void record(std::uint64_t tick, const hal::SensorFrame& sensors) noexcept;

  /// The offset asked for last (outcome Pending while it is in progress).
  [[nodiscard]] const OpenLoopRecord& last() const noexcept { return record_; }
  /// An offset is in progress (until the record() of the tick the law left OpenLoop in).
  [[nodiscard]] bool in_progress() const noexcept { return active_; }

 private:
  /// A new record for `c` (the next serial), its outcome yet to be set.
  [[nodiscard]] OpenLoopRecord begin_record(const StationCommand& c,
                                            std::uint64_t tick) const noexcept;
  /// Fades the offset out once the fight it causes is half way to tripping (Ended).
  void end_near_limits(std::size_t actuator, const hal::SensorFrame& sensors) noexcept;

  const config::SafetyConfig& limits_;
  control::servo::ServoController& law_;
  const SafetySupervisor& safety_;
  const control::servo::RigCommand no_command_{};  ///< OpenLoop follows no command
  OpenLoopRecord record_{};
  bool active_ = false;
  bool stopped_ = false;
  bool cut_ = false;  ///< ended by Disarm or a trip that nulls the valves
  double fight_start_ = 0;
  int table_ = 0;  ///< the table of the valve under test
};

}  // namespace shake::daemon
