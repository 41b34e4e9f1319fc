// The rig under servo control, seen from the non-RT side: backend, servo thread, hydraulics.
//
// RigSession starts the RT runner with a ServoStation as its tick body. The job thread uses its
// blocking operations (hydraulics on/off, playing a run to its end, reset); they wait on the
// rig's own time (simulated time in virtual-time mode), polled from the status atomics, and
// post station commands (the job thread is the command ring's one producer). Any other thread
// may call the non-blocking ones (request_stop, request_abort, offer_gains, cut_supply,
// status): they never wait for the servo thread. Nothing here runs on the RT thread.
//
// Cancellation: a job takes a RunTicket when it is accepted; a stop or abort requested after
// that refuses each of the job's runs that has not started, ends the one playing, and cancels
// `hydraulics on` between two of its polls (valves at null, pressure off).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "config/rig_config.hpp"
#include "daemon/rt/rt_runner.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/servo_station.hpp"
#include "hal/backend.hpp"

namespace shake::daemon {

enum class HydraulicsState : std::uint8_t { Off, Low, High };
const char* hydraulics_name(HydraulicsState s);

/// How `hydraulics on` ended.
struct HydraulicsOn {
  enum class Result : std::uint8_t { Reached, Cancelled, Failed } result = Result::Failed;
  std::string message;  ///< for Failed: what was not reached, or the fault
};

/// A run played to its end (or until stopped, aborted or faulted).
struct PlayResult {
  RunOutcome outcome = RunOutcome::Pending;
  Eigen::MatrixXd response_g;  ///< samples x channels (zeros past the point reached)
  Eigen::MatrixXd feedback_m;  ///< samples x channels
  ActuatorRecord actuators;    ///< every actuator, when the config records them
  std::int64_t samples_played = 0;
};

/// What a run is meant to reproduce, for the live view: the reference of a control run,
/// samples x channels in g, aligned with the run's samples.
struct RunTarget {
  std::uint32_t run_id = 0;
  Eigen::MatrixXf g;
};

class RigSession {
 public:
  /// Configures the backend (no valve moves); throws std::runtime_error with the reason.
  RigSession(const config::RigConfig& rig, bool virtual_time);
  ~RigSession();
  RigSession(const RigSession&) = delete;
  RigSession& operator=(const RigSession&) = delete;

  /// Hardens (real time), activates the backend (valves at null) and starts the servo thread.
  rt::RtReport start();
  /// Valves to null, pressure off, servo thread stopped, backend inactive (idempotent).
  void shutdown();

  // --- job thread: blocking ----------------------------------------------------------------
  /// Low pressure, dwell, high pressure; then the servo holds position. Polls `ticket`: a stop
  /// or abort since it was taken cancels at once (valves at null, pressure off).
  HydraulicsOn hydraulics_on(const RunTicket& ticket);
  /// Commissioning: the low stage only (pressure, dwell), the servo off and the valves at null,
  /// for valve polarity before any loop is closed; cancelled as hydraulics_on() is.
  HydraulicsOn hydraulics_low(const RunTicket& ticket);
  /// Valves to null, then pressure off.
  void hydraulics_off();
  /// Plays `run` to its end (or until stopped, aborted or faulted); `progress` is called with
  /// the fraction done from this thread about every 1 % of the run.
  RunOutcome play(PlayRun& run, const std::function<void(double)>& progress = {});
  /// Builds the run (off the RT path) and plays it under `ticket`. `target_g` (samples x
  /// channels, g), when given, is what the run is meant to reproduce: run_target() while it plays.
  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m, const RunTicket& ticket,
                  const std::function<void(double)>& progress = {},
                  const Eigen::MatrixXd* target_g = nullptr);
  /// How long open_loop() lets the hold settle before the offset, at most.
  static constexpr double kOpenLoopSettleS = 2.0;
  /// Commissioning: valve `actuator` (global index) at `offset` for `seconds` with every other
  /// valve at null and no servo loop, then the servo holds where the table is. Refused by the
  /// station unless it holds with no fault; a stop fades the offset out, an abort ramps it to
  /// null, a trip ends it as the fault's action says. Returns the station's record of it.
  OpenLoopRecord open_loop(int actuator, double offset, double seconds, const RunTicket& ticket);
  /// Clears a latched fault once the valves are null and the pressure off. A backend that is not
  /// active (an I/O failure: Error, or a failed reconfigure) is reconfigured first (close, reopen,
  /// bind, check) and made active again; if that fails, the fault stays and the board's message is
  /// returned.
  std::optional<std::string> reset();

  // --- any thread: never blocks ------------------------------------------------------------
  [[nodiscard]] RunTicket ticket() const { return station_->ticket(); }
  /// How a job holding `ticket` was cancelled since, if it was.
  [[nodiscard]] std::optional<RunOutcome> cancellation(const RunTicket& ticket) const;
  void request_stop() { station_->request_stop(); }    ///< the run fades out to hold
  void request_abort() { station_->request_abort(); }  ///< valves ramp to null; servo off
  /// Supply set-point to zero at once (the pump ramps down); used when pressurising is cancelled.
  void cut_supply();
  /// New servo gains from the next tick; false when the mailbox is full.
  bool offer_gains(const control::servo::ServoGains& gains) { return station_->offer_gains(gains); }

  /// The supply stage: what the session pressurised to, or Off once the supply set-point is
  /// zero (a trip's hydraulics_off cut it in the servo thread, or the session did).
  [[nodiscard]] HydraulicsState hydraulics() const;
  [[nodiscard]] StationStatus status() const { return station_->status(); }
  [[nodiscard]] rt::LatencySnapshot latency() const { return runner_->status(); }
  /// The backend's last failure (device, channel, driver's words), empty if none. Non-RT.
  [[nodiscard]] std::string backend_error() const;
  /// The backend's I/O time and ioctls per tick (any backend). Any thread.
  [[nodiscard]] hal::IoStats io_stats() const { return backend_->io_stats(); }
  [[nodiscard]] std::uint64_t progress_ticks() const { return runner_->progress(); }
  [[nodiscard]] SampleRing& samples() { return station_->samples(); }
  /// Every latched fault and the start of every warning; one consumer (the supervisor's poll).
  [[nodiscard]] SafetyEventRing& safety_events() { return station_->safety_events(); }
  [[nodiscard]] rt::LoopEventRing& loop_events() { return runner_->events(); }
  [[nodiscard]] const config::RigConfig& rig() const { return rig_; }
  [[nodiscard]] bool virtual_time() const { return virtual_time_; }
  /// The target of the run playing, if it has one (the telemetry's `<channel>.reference`).
  [[nodiscard]] std::shared_ptr<const RunTarget> run_target() const;

 private:
  void post(const StationCommand& c);
  /// Ticks the rig for `seconds` of rig time (virtual: keeps the station awake for them), or
  /// until `stop()` says so; true when the time ran out without stop() saying so.
  bool run_for(double seconds, const std::function<bool()>& stop = {});
  /// Waits until `done()` or `seconds` of rig time have passed; true if done.
  bool wait_rig_time(double seconds, const std::function<bool()>& done);
  void depressurise();
  /// Low pressure and its dwell (hydraulics_on's first stage, hydraulics_low's whole).
  HydraulicsOn low_stage(const RunTicket& ticket);
  /// Cancelled while pressurising: supply cut, valves at null, pressure off.
  HydraulicsOn cancel_pressure();

  config::RigConfig rig_;
  bool virtual_time_;
  std::unique_ptr<hal::Backend> backend_;
  mutable std::mutex backend_mutex_;  ///< reset's reconfigure against backend_error()
  std::unique_ptr<ServoStation> station_;
  std::unique_ptr<rt::RtRunner<ServoStation>> runner_;
  std::mutex post_mutex_;  ///< the job thread and shutdown (main thread) take turns posting
  std::atomic<HydraulicsState> hydraulics_{HydraulicsState::Off};
  std::atomic<std::uint32_t> next_run_id_{1};
  mutable std::mutex target_mutex_;
  std::shared_ptr<const RunTarget> target_;
  bool started_ = false;
};

}  // namespace shake::daemon
