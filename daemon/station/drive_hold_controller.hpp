// The drive/hold controller of the servo station: the closed-loop servo law playing a run's
// drive, fading it in from the hold pose and out to it, holding the pose; and the law's two
// ways to null (the 50 ms abort ramp, off). In charge in every servo mode but OpenLoop.
//
// It steers the station's one control::servo::ServoController (the law: estimator, hold pose,
// mode and fades, its gains; the open-loop valve test steers the same law in its OpenLoop
// mode, so that the estimate, the hold pose and the abort ramp carry over between the two)
// and keeps what playing a run takes besides the law: the run (a PlayRun the job thread
// allocated and owns), the index of its next sample, the command of the tick, and which
// table DOF each of the run's columns is.
//
// Each tick (RT thread; noexcept, no allocation, no syscall):
//   tick(sensors, valve)  the run's command at its index, if a run plays (else the last one:
//                         the fade-out after a run's last sample starts from it) -> the law's
//                         tick -> a command for every valve
//   record(...)           after the safety supervisor and the write: the run's response
//                         sample (the law's estimate of each channel's table DOF) and, every
//                         n-th sample, its actuators' (readings, valves) and each table's DOF
//                         reference; at its last sample the run ends Completed and the law fades
//                         out to hold; a run a stop faded out ends Stopped once back at hold. A run
//                         that ends while a fault is latched ends Faulted.
// Switching (the station's commands and requests, at the start of a tick; trips in the tick):
//   arm()         Off -> Hold at the measured pose, unless a fault is latched (bumpless: the
//                 law's filters ran while off, and its first output is the null of Off)
//   start(run)    Hold, no run, no fault -> Drive: the drive faded in from the hold pose;
//                 false (refused) otherwise
//   stop()        a run playing in Drive fades out to hold (its drive plays on under the
//                 fade); nothing else to stop
//   abort()       the run ends Aborted; the valve commands ramp to null (then Off)
//   disarm()      the run ends Aborted; valves null at once, unless an abort ramp runs (it
//                 finishes: `abort` then `hydraulics off` does not snap the valves shut)
//   trip(action)  a latched fault's action: stop fades to hold (a run plays on through the
//                 fade and ends Faulted); abort and hydraulics off null the valves now
// The open-loop valve test takes over from Hold or Off (open_loop_controller.hpp) and gives
// the law back in Hold at the pose measured then, or Off, or in its abort ramp.
#pragma once

#include <cstdint>
#include <span>

#include "config/rig_config.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/station/channel_map.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/safety_supervisor.hpp"

namespace shake::daemon {

class DriveHoldController {
 public:
  /// Non-RT. `law` and `safety` outlive the controller (the station owns all three).
  DriveHoldController(const config::RigConfig& rig, control::servo::ServoController& law,
                      const SafetySupervisor& safety);
  DriveHoldController(const DriveHoldController&) = delete;
  DriveHoldController& operator=(const DriveHoldController&) = delete;

  // --- RT thread: noexcept, no allocation ------------------------------------------------
  void arm() noexcept;
  [[nodiscard]] bool start(PlayRun& run) noexcept;
  void stop() noexcept;
  void abort() noexcept;
  void disarm() noexcept;
  void trip(config::TripAction action) noexcept;

  void tick(const control::servo::SensorView& sensors, std::span<double> valve) noexcept;
  /// `sensors` and `valve` (the commands written), `supply_pa`: the tick's, for the run's
  /// actuator record.
  void record(const control::servo::SensorView& sensors, std::span<const double> valve,
              double supply_pa) noexcept;

  /// The run being played (nullptr: none). RT thread only.
  [[nodiscard]] const PlayRun* run() const noexcept { return run_; }
  /// Samples of it recorded so far.
  [[nodiscard]] std::int64_t run_index() const noexcept { return run_index_; }

 private:
  void record_actuators(const control::servo::SensorView& sensors, std::span<const double> valve,
                        double supply_pa) noexcept;
  /// Publishes the run's outcome and lets go of it (the owner may free it from then on).
  void end_run(RunOutcome outcome) noexcept;
  /// A stop was received: the run plays on through the law's fade-out.
  [[nodiscard]] bool stopping() const noexcept;

  control::servo::ServoController& law_;
  const SafetySupervisor& safety_;
  const ChannelMap channels_;
  control::servo::RigCommand command_{};
  PlayRun* run_ = nullptr;
  std::int64_t run_index_ = 0;
};

}  // namespace shake::daemon
