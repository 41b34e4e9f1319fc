// The rig under servo control, seen from the non-RT side: backend, servo thread, hydraulics.
//
// RigSession starts the RT runner with a ServoStation as its tick body and offers blocking
// operations for the daemon core and the learning thread: hydraulics on/off (low stage, dwell,
// high stage, then the servo holds position), playing a PlayRun to its end, stop, abort,
// reset, gain swaps. All waits are on the rig's own time (simulated time in virtual-time
// mode), polled from the status atomics; nothing here runs on the RT thread.
#pragma once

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

  /// Low pressure, dwell, high pressure; then the servo holds position. Error text or nothing.
  std::optional<std::string> hydraulics_on();
  /// Valves to null, then pressure off.
  void hydraulics_off();
  [[nodiscard]] HydraulicsState hydraulics() const { return hydraulics_.load(); }

  /// Plays `run` to its end (or until stopped, aborted or faulted); `progress` is called with
  /// the fraction done from this thread about every 1 % of the run.
  RunOutcome play(PlayRun& run, const std::function<void(double)>& progress = {});
  void stop();   ///< fade the run out to hold
  void abort();  ///< valves ramp to null; servo off
  /// Clears a latched fault once the valves are null and the pressure off.
  void reset();
  void set_gains(const control::servo::ServoGains& gains);

  [[nodiscard]] StationStatus status() const { return station_->status(); }
  [[nodiscard]] rt::LatencySnapshot latency() const { return runner_->status(); }
  [[nodiscard]] std::uint64_t progress_ticks() const { return runner_->progress(); }
  [[nodiscard]] SampleRing& samples() { return station_->samples(); }
  [[nodiscard]] rt::LoopEventRing& loop_events() { return runner_->events(); }
  [[nodiscard]] const config::RigConfig& rig() const { return rig_; }
  [[nodiscard]] bool virtual_time() const { return virtual_time_; }

 private:
  void post(const StationCommand& c);
  /// Ticks the rig for `seconds` of rig time (virtual: keeps the station awake for them).
  void run_for(double seconds);
  /// Waits until `done()` or `seconds` of rig time have passed; true if done.
  bool wait_rig_time(double seconds, const std::function<bool()>& done);

  config::RigConfig rig_;
  bool virtual_time_;
  std::unique_ptr<hal::Backend> backend_;
  std::unique_ptr<ServoStation> station_;
  std::unique_ptr<rt::RtRunner<ServoStation>> runner_;
  std::mutex post_mutex_;
  std::atomic<HydraulicsState> hydraulics_{HydraulicsState::Off};
  bool started_ = false;
};

}  // namespace shake::daemon
