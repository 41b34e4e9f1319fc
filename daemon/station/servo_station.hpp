// The servo thread's tick body: read -> control law -> safety monitor -> write -> record.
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
//   status()           RT -> anyone: relaxed atomics, each field consistent on its own
//   safety_events()    RT -> one consumer: every latched fault and the start of every warning
//   (status() also publishes the fault record and the last warning each whole: rt::SeqPublished)
// The safety monitor (control/safety/safety_monitor.hpp) runs every tick after the servo law;
// its trip is latched with its action: stop (fade to hold), abort (valve outputs null in the
// same tick), hydraulics off (abort and supply target 0). A latched stop escalates to a later
// abort or hydraulics off. Reset is refused while the latched fault's cause is present.
// In virtual time the station blocks (futex wait on an atomic) at the start of a tick while
// nothing is happening (no run, no fade, no pressure ramp, no keep-alive), so an idle
// simulated daemon does not burn a core and simulated time stands still.
#pragma once

#include <atomic>
#include <cstdint>

#include "config/rig_config.hpp"
#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/rt/pacer.hpp"
#include "daemon/rt/periodic_loop.hpp"
#include "daemon/rt/seq_published.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/station_types.hpp"
#include "hal/backend.hpp"

namespace shake::daemon {

using StationCommandRing = rt::SpscRing<StationCommand, 64>;
using GainsRing = rt::SpscRing<control::servo::ServoGains, 8>;
using SampleRing = rt::SpscRing<SampleRecord, 8192>;
using SafetyEventRing = rt::SpscRing<FaultRecord, 64>;

struct StationStatus {
  std::uint64_t tick = 0;
  double time_s = 0;
  control::servo::ServoMode servo_mode = control::servo::ServoMode::Off;
  FaultCode fault = FaultCode::None;
  int fault_actuator = -1;
  double supply_pressure_pa = 0;
  std::uint32_t run_id = 0;
  std::int64_t run_index = 0;
  double max_internal_pressure_pa = 0;
  std::uint64_t ticks_with_commands = 0;
  FaultRecord fault_record;                     ///< the latched fault, whole (trip.code None: none)
  FaultRecord last_warning;                     ///< the last indicate-level crossing
  std::uint64_t warnings = 0;                   ///< warnings started so far
  SupplyStage supply_stage = SupplyStage::Off;  ///< measured, not asked for
  control::safety::Margins margins;             ///< how close each safety test came to tripping
  OpenLoopRecord open_loop;                     ///< the last open-loop valve offset
};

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
  [[nodiscard]] SafetyEventRing& safety_events() noexcept { return safety_events_; }
  /// Commands executed so far (the supervisor waits on this to know a command took effect).
  [[nodiscard]] std::uint64_t commands_done() const noexcept {
    return commands_done_.load(std::memory_order_acquire);
  }

 private:
  void apply(const StationCommand& command, std::uint64_t tick) noexcept;
  /// Stop and abort requests not seen yet; gains offered.
  void take_requests() noexcept;
  void wake() noexcept;
  /// Runs the safety monitor on this tick's readings and latches (or warns) what it finds.
  void check_sensors(std::uint64_t tick) noexcept;
  /// A fault the station itself detects (I/O, deadline, control law), with the fastest stop.
  void latch_fault(FaultCode code, int actuator, std::uint64_t tick) noexcept;
  void latch_fault(const control::safety::Trip& trip, std::uint64_t tick) noexcept;
  void warn(const control::safety::Trip& trip, std::uint64_t tick) noexcept;
  /// Reset: clears the latched fault unless its cause is still present.
  void clear_fault() noexcept;
  /// After a latch: the ticks the valves reached null and the table came to rest; the cause.
  void track_fault(std::uint64_t tick) noexcept;
  /// What "the cause is gone" means, per fault: docs/safety.md, "Faults, status and reset".
  [[nodiscard]] bool cause_present() const noexcept;
  /// Publishes the run's outcome and lets go of it (the owner may free it from then on).
  void end_run(RunOutcome outcome) noexcept;
  /// A stop was received: the run plays on through the servo's fade-out.
  [[nodiscard]] bool stopping() const noexcept;
  void record_run_sample() noexcept;
  /// OpenLoop command: refused (ticket, fault, not holding) or begun.
  void start_open_loop(const StationCommand& c, std::uint64_t tick) noexcept;
  /// After the servo's tick: the open-loop offset's readings, and its end.
  void track_open_loop(std::uint64_t tick) noexcept;
  /// Fades the offset out once the fight it causes is half way to tripping (Ended).
  void end_open_loop_near_limits(std::size_t actuator) noexcept;
  void push_sample(std::uint64_t tick) noexcept;
  void publish_status(std::uint64_t tick) noexcept;
  [[nodiscard]] bool busy(std::uint64_t tick) const noexcept;
  void wait_while_idle(std::uint64_t tick) noexcept;

  const config::RigConfig& rig_;
  hal::Backend& backend_;
  const bool virtual_time_;
  control::servo::ServoController servo_;
  hal::SensorFrame sensors_{};
  hal::CommandFrame command_{};
  control::servo::RigCommand rig_command_{};
  control::safety::SafetyMonitor monitor_;
  std::array<double, hal::kMaxActuators> applied_{};  ///< valve commands written last tick
  std::array<int, kMaxChannels> channel_table_{};
  std::array<int, kMaxChannels> channel_dof_{};
  int channels_ = 0;
  int actuators_ = 0;

  PlayRun* run_ = nullptr;  // RT thread only
  std::int64_t run_index_ = 0;
  FaultCode fault_ = FaultCode::None;
  int fault_actuator_ = -1;
  FaultRecord record_{};  // RT thread only; published through st_record_
  FaultRecord warning_{};
  bool warned_last_tick_ = false;
  std::uint64_t warnings_ = 0;
  bool io_failed_ = false;     ///< this tick's read or write failed
  bool io_suspended_ = false;  ///< SuspendIo..ResumeIo: the backend is not ours to call
  bool loop_faulted_ = false;  ///< the runner's miss fault, as of this tick
  std::uint64_t keep_alive_until_ = 0;
  OpenLoopRecord open_loop_{};  // RT thread only; published through st_open_loop_
  bool open_loop_active_ = false;
  bool open_loop_stopped_ = false;
  bool open_loop_cut_ = false;  ///< ended by Disarm or a trip that nulls the valves
  double open_loop_fight_start_ = 0;
  int open_loop_table_ = 0;  ///< the table of the valve under test

  StationCommandRing commands_;
  GainsRing gains_;
  std::atomic<std::uint64_t> stop_requests_{0};
  std::atomic<std::uint64_t> abort_requests_{0};
  std::uint64_t stops_seen_ = 0;  // RT thread only
  std::uint64_t aborts_seen_ = 0;
  SampleRing samples_;
  SafetyEventRing safety_events_;
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<bool> released_{false};
  std::atomic<std::uint64_t> commands_done_{0};

  // status, published every tick
  std::atomic<std::uint64_t> st_tick_{0};
  std::atomic<double> st_time_{0};
  std::atomic<std::uint8_t> st_mode_{0};
  std::atomic<std::uint8_t> st_fault_{0};
  std::atomic<int> st_fault_actuator_{-1};
  std::atomic<double> st_supply_{0};
  std::atomic<std::uint32_t> st_run_id_{0};
  std::atomic<std::int64_t> st_run_index_{0};
  std::atomic<double> st_internal_{0};
  rt::SeqPublished<FaultRecord> st_record_;
  rt::SeqPublished<FaultRecord> st_warning_;
  std::atomic<std::uint64_t> st_warnings_{0};
  std::atomic<std::uint8_t> st_supply_stage_{0};
  rt::SeqPublished<control::safety::Margins> st_margins_;
  rt::SeqPublished<OpenLoopRecord> st_open_loop_;
};

}  // namespace shake::daemon
