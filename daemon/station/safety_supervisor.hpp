// The fault latch of the servo station: the safety monitor's trips (and the faults the station
// detects itself) latched with their action, escalated, followed to null and rest, and cleared
// by a reset only once their cause is gone. It decides; the station acts (docs/safety.md).
//
// Each tick (RT thread; noexcept, no allocation, no syscall, no string):
//   check(readings, law, ...)  runs control/safety's SafetyMonitor on this tick's readings
//                              with the law's fresh estimates; a trip is latched (latch()),
//                              an indicate-level crossing is a warning (one per crossing)
//   latch(code | trip, ...)    a fault: the first one is the record (and an event); a later
//                              one only if its action is stronger (stop < abort < hydraulics
//                              off), which the record then names as `escalated_by`
//   track(valve, ...)          after the write: the first tick of every valve at null, the
//                              first of the table at rest, whether the cause is present
// Both latch() and check() return the action the station must take now, in this tick: none
// (nothing new, or a weaker trip than the one latched), Stop (fade to hold in closed loop),
// Abort (every valve null at once), HydraulicsOff (that, and the supply target 0). The
// station applies it to the controller in charge (drive_hold_controller.hpp,
// open_loop_controller.hpp); the supervisor never touches the law or the backend.
// Switching: reset(causes) clears the latch unless the cause is present (Io: this tick's I/O
// failed; Deadline: the loop's miss fault; ControlInvalid: gone with the valves at null; the
// monitor's own trips: its test fails now). Nothing is switched to or from: the supervisor
// runs every tick, latched or not.
// State: the monitor (its filters and persistence counters), the latched record (its trip,
// code None when nothing is latched), the last warning, the count of warnings, and the ring
// of events (every latch and the start of every warning, for the log: one consumer).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "config/rig_config.hpp"
#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

using SafetyEventRing = rt::SpscRing<FaultRecord, 64>;

/// The causes of the faults the station itself latches, as of now.
struct StationCauses {
  bool io_failed = false;     ///< this tick's read or write failed (or the I/O is suspended)
  bool loop_faulted = false;  ///< the runner's consecutive-miss fault
};

class SafetySupervisor {
 public:
  /// Non-RT: builds the monitor for the rig.
  explicit SafetySupervisor(const config::RigConfig& rig);
  SafetySupervisor(const SafetySupervisor&) = delete;
  SafetySupervisor& operator=(const SafetySupervisor&) = delete;

  // --- RT thread: noexcept, no allocation ------------------------------------------------
  /// Runs the monitor on `readings` (the law has ticked on them) and latches or warns.
  [[nodiscard]] std::optional<config::TripAction> check(const control::safety::Readings& readings,
                                                        const control::servo::ServoController& law,
                                                        std::uint64_t tick, double time_s) noexcept;
  /// A fault the station detects (I/O, deadline, control law): action abort.
  [[nodiscard]] std::optional<config::TripAction> latch(FaultCode code, int actuator,
                                                        std::uint64_t tick, double time_s) noexcept;
  [[nodiscard]] std::optional<config::TripAction> latch(const control::safety::Trip& trip,
                                                        std::uint64_t tick, double time_s) noexcept;
  /// Reset: clears the latched fault unless its cause is still present.
  void reset(const StationCauses& now) noexcept;
  /// After the write of `valve` (every actuator's output): null and rest ticks, the cause.
  void track(std::span<const double> valve, std::uint64_t tick, const StationCauses& now) noexcept;

  [[nodiscard]] bool latched() const noexcept { return record_.trip.code != FaultCode::None; }
  [[nodiscard]] FaultCode fault() const noexcept { return record_.trip.code; }
  [[nodiscard]] int fault_actuator() const noexcept { return record_.trip.actuator; }
  /// The latched fault (trip.code None: none).
  [[nodiscard]] const FaultRecord& record() const noexcept { return record_; }
  [[nodiscard]] const FaultRecord& last_warning() const noexcept { return warning_; }
  [[nodiscard]] std::uint64_t warnings() const noexcept { return warnings_; }
  /// What "the cause is gone" means, per fault: docs/safety.md, "Faults, status and reset".
  [[nodiscard]] bool cause_present(const StationCauses& now) const noexcept;
  [[nodiscard]] const control::safety::SafetyMonitor& monitor() const noexcept { return monitor_; }
  /// Latched faults and started warnings, for the log and events (one consumer, any thread).
  [[nodiscard]] SafetyEventRing& events() noexcept { return events_; }

 private:
  void warn(const control::safety::Trip& trip, std::uint64_t tick, double time_s) noexcept;

  control::safety::SafetyMonitor monitor_;
  FaultRecord record_{};
  FaultRecord warning_{};
  bool warned_last_tick_ = false;
  std::uint64_t warnings_ = 0;
  SafetyEventRing events_;
};

}  // namespace shake::daemon
