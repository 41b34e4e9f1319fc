// The servo thread's tick body: read -> the controller in charge -> safety -> write -> record.
//
// ServoStation is what the RT runner calls every period. Everything it touches is allocated
// in the constructor; the tick is noexcept and calls nothing but the backend's read/write.
// Non-RT threads talk to it only through lock-free structures, and none of them ever waits:
//   post()             job thread -> RT commands (SPSC ring; its one producer), e.g. a run to
//                      play or an open-loop valve offset (commissioning)
//   request_stop/abort any thread -> RT: counters the tick compares with what it has seen, so
//                      no request is lost and none is applied twice
//   offer_gains()      socket thread -> RT: new servo gains (SPSC ring; its one producer)
//   samples()          RT -> recorder/monitor records (SPSC ring; one consumer)
//   status()           RT -> anyone: relaxed atomics, each field consistent on its own; the
//                      fault record, the last warning, the margins and the last open-loop
//                      record each whole (StatusBoard, status_board.hpp)
//   safety_events()    RT -> one consumer: every latched fault and the start of every warning
//
// What it is made of (each in its own file, each tick noexcept and allocation-free):
//   control::servo::ServoController  the servo law: estimator, hold pose, modes and fades,
//                      gains; one for the station, steered by the two controllers below
//   DriveHoldController  (drive_hold_controller.hpp) in charge in every servo mode but
//                      OpenLoop: arm, hold, a run's drive faded in and out, abort ramp, off
//   OpenLoopController (open_loop_controller.hpp) in charge in OpenLoop: commissioning's
//                      one valve at an offset, every other at null, and its record
//   SafetySupervisor   (safety_supervisor.hpp) the fault latch: runs the safety monitor
//                      every tick after the law, latches its trips and the station's own
//                      faults with their action, escalates, refuses reset while the cause is
//                      present; the station applies the action to the controller in charge:
//                      stop (fade to hold), abort (valve outputs null in the same tick),
//                      hydraulics off (abort and supply target 0)
// The station itself keeps the rest: the command ring and the stop/abort counters (a run or
// an offset whose ticket predates a request is refused), which controller is in charge (the
// law's mode says: OpenLoop or not; the switch is bumpless, as the law's modes are), the
// backend's I/O and its faults, the sample ring, the status it publishes, and the pacing.
// In virtual time the station blocks (futex wait on an atomic) at the start of a tick while
// nothing is happening (no run, no fade, no pressure ramp, no keep-alive), so an idle
// simulated daemon does not burn a core and simulated time stands still.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

#include "config/rig_config.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/rt/pacer.hpp"
#include "daemon/rt/periodic_loop.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "daemon/station/channel_map.hpp"
#include "daemon/station/drive_hold_controller.hpp"
#include "daemon/station/open_loop_controller.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/safety_supervisor.hpp"
#include "daemon/station/station_types.hpp"
#include "daemon/station/status_board.hpp"
#include "hal/backend.hpp"

namespace shake::daemon {

using StationCommandRing = rt::SpscRing<StationCommand, 64>;
using GainsRing = rt::SpscRing<control::servo::ServoGains, 8>;
using SampleRing = rt::SpscRing<SampleRecord, 8192>;

class ServoStation final : public rt::Pacer {
 public:
  ServoStation(const config::RigConfig& rig, hal::Backend& backend, bool virtual_time);
  ServoStation(const ServoStation&) = delete;
  ServoStation& operator=(const ServoStation&) = delete;

  /// The tick body. \note real-time safe.
  void operator()(const rt::TickInfo& info) noexcept;
  /// The loop's pacer when the backend paces (`pacing: daq`): the board's next scan, unless a
  /// reset has the backend (SuspendIo), when the loop's clock paces. RT thread only.
  /// \note real-time safe.
  rt::Pace wait_next_period() noexcept override;

  /// Job thread (single producer): queue a command for the next tick. False when full.
  bool post(const StationCommand& command) noexcept;
  /// Any thread, never blocks: the run in progress fades out to hold; a run whose ticket
  /// predates this request will not start.
  void request_stop() noexcept;
  /// Any thread, never blocks: the valve commands ramp to null (servo off); a run whose ticket
  /// predates this request will not start.
  void request_abort() noexcept;
  /// The stop and abort requests made so far (a job's runs carry it).
  [[nodiscard]] RunTicket ticket() const noexcept;
  /// Socket thread (single producer): gains for the next tick. False when the mailbox is full.
  bool offer_gains(const control::servo::ServoGains& gains) noexcept;
  /// Supervisor: wake a virtual-time station for shutdown (it then never blocks again).
  void release() noexcept;

  [[nodiscard]] StationStatus status() const noexcept;
  [[nodiscard]] SampleRing& samples() noexcept { return samples_; }
  /// Latched faults and started warnings, for the log and events (one consumer).
  [[nodiscard]] SafetyEventRing& safety_events() noexcept { return safety_.events(); }
  /// Commands executed so far (the supervisor waits on this to know a command took effect).
  [[nodiscard]] std::uint64_t commands_done() const noexcept {
    return commands_done_.load(std::memory_order_acquire);
  }

 private:
  void apply(const StationCommand& command, std::uint64_t tick) noexcept;
  /// Stop and abort requests not seen yet; gains offered.
  void take_requests() noexcept;
  void wake() noexcept;
  /// The open-loop valve test is in charge (the law is in OpenLoop), else the drive/hold
  /// controller.
  [[nodiscard]] bool open_loop_in_charge() const noexcept;
  /// Runs the safety supervisor on this tick's readings and takes the action it latched.
  void check_sensors(std::uint64_t tick) noexcept;
  /// A fault the station itself detects (I/O, deadline, control law), with the fastest stop.
  void latch_fault(FaultCode code, int actuator, std::uint64_t tick) noexcept;
  /// What a latch asks for, now, of the controller in charge (and of the supply).
  void take_action(std::optional<config::TripAction> action) noexcept;
  [[nodiscard]] StationCauses causes() const noexcept { return {io_failed_, loop_faulted_}; }
  /// OpenLoop command: refused (ticket, run) or handed to the open-loop controller.
  void start_open_loop(const StationCommand& c, std::uint64_t tick) noexcept;
  void push_sample(std::uint64_t tick) noexcept;
  void publish_status(std::uint64_t tick) noexcept;
  [[nodiscard]] bool busy(std::uint64_t tick) const noexcept;
  void wait_while_idle(std::uint64_t tick) noexcept;

  const config::RigConfig& rig_;
  hal::Backend& backend_;
  const bool virtual_time_;
  const ChannelMap channels_;  ///< for the sample records
  const int actuators_;
  control::servo::ServoController servo_;  ///< the law both controllers steer
  SafetySupervisor safety_;
  DriveHoldController drive_;
  OpenLoopController open_loop_;
  hal::SensorFrame sensors_{};
  hal::CommandFrame command_{};
  std::array<double, hal::kMaxActuators> applied_{};  ///< valve commands written last tick
  bool io_failed_ = false;                            ///< this tick's read or write failed
  bool io_suspended_ = false;  ///< SuspendIo..ResumeIo: the backend is not ours to call
  bool loop_faulted_ = false;  ///< the runner's miss fault, as of this tick
  std::uint64_t keep_alive_until_ = 0;

  StationCommandRing commands_;
  GainsRing gains_;
  std::atomic<std::uint64_t> stop_requests_{0};
  std::atomic<std::uint64_t> abort_requests_{0};
  std::uint64_t stops_seen_ = 0;  // RT thread only
  std::uint64_t aborts_seen_ = 0;
  SampleRing samples_;
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<bool> released_{false};
  std::atomic<std::uint64_t> commands_done_{0};

  StatusBoard status_;  ///< published every tick
};

}  // namespace shake::daemon
