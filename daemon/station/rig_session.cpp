#include "daemon/station/rig_session.hpp"

#include "hal/make_backend.hpp"

#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace shake::daemon {

const char* hydraulics_name(HydraulicsState s) {
  switch (s) {
    case HydraulicsState::Off:
      return "off";
    case HydraulicsState::Low:
      return "low";
    case HydraulicsState::High:
      return "high";
  }
  return "?";
}

RigSession::RigSession(const config::RigConfig& rig, bool virtual_time)
    : rig_(rig), virtual_time_(virtual_time) {
  if (virtual_time && rig.backend.kind != config::BackendKind::Sim) {
    throw std::runtime_error("--virtual-time needs the simulated backend (backend.kind: sim)");
  }
  backend_ = hal::make_backend(rig_);
  if (auto error = backend_->configure(rig_)) throw std::runtime_error(*error);
  station_ = std::make_unique<ServoStation>(rig_, *backend_, virtual_time_);
  runner_ = std::make_unique<rt::RtRunner<ServoStation>>(
      rt::RunnerOptions::from_rig(rig_, virtual_time_), *station_);
}

RigSession::~RigSession() {
  shutdown();
}

rt::RtReport RigSession::start() {
  if (auto error = backend_->activate()) {
    rt::RtReport report;
    report.fail(true, "backend: " + *error);
    return report;
  }
  rt::RtReport report = runner_->start();
  started_ = report.ok();
  if (!started_) backend_->deactivate();
  return report;
}

void RigSession::shutdown() {
  if (!started_) return;
  if (status().servo_mode != control::servo::ServoMode::Off) {
    post({StationCommandKind::Abort});
    wait_rig_time(1.0, [&] { return status().servo_mode == control::servo::ServoMode::Off; });
  }
  hydraulics_off();
  station_->release();
  runner_->stop();
  backend_->deactivate();
  started_ = false;
}

void RigSession::post(const StationCommand& c) {
  // The command ring has one producer; operator and learning threads take turns here. The RT
  // side never takes this lock.
  const std::lock_guard lock(post_mutex_);
  const auto before = station_->commands_done();
  while (!station_->post(c)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // Wait until the RT thread has taken it (one tick), so callers see its effect in status().
  while (station_->commands_done() <= before && runner_->thread().started()) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

bool RigSession::wait_rig_time(double seconds, const std::function<bool()>& done) {
  const double start = status().time_s;
  const auto wall_start = std::chrono::steady_clock::now();
  // Virtual time runs faster than the wall; the wall bound only catches a stalled thread.
  const double wall_limit = seconds * 2 + 5;
  while (!done()) {
    if (status().time_s - start >= seconds) return done();
    const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
    if (wall.count() > wall_limit) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void RigSession::run_for(double seconds) {
  const auto ticks = static_cast<std::uint64_t>(std::ceil(seconds * rig_.fs_hz));
  const std::uint64_t until = status().tick + ticks;
  StationCommand keep{StationCommandKind::KeepAlive};
  keep.until_tick = until;
  post(keep);
  // status().tick is the index of the last tick run; the station goes idle after tick until-1.
  wait_rig_time(seconds + 1.0, [&] { return status().tick + 1 >= until; });
}

std::optional<std::string> RigSession::hydraulics_on() {
  if (status().fault != FaultCode::None) {
    return std::string("fault latched (") + fault_name(status().fault) + "): reset first";
  }
  const auto& h = rig_.hydraulics;
  backend_->set_supply_pressure_target(h.low_pressure_pa);
  hydraulics_ = HydraulicsState::Low;
  run_for(h.pressure_ramp_s + h.low_to_high_delay_s);
  if (!(status().supply_pressure_pa >= 0.9 * h.low_pressure_pa)) {  // NaN: not reached
    backend_->set_supply_pressure_target(0);
    hydraulics_ = HydraulicsState::Off;
    return "low pressure not reached: supply at " +
           std::to_string(status().supply_pressure_pa / 1e6) + " MPa";
  }
  // The servo takes over at low pressure, so that the table holds while the pressure rises.
  post({StationCommandKind::Arm});
  backend_->set_supply_pressure_target(h.supply_pressure_pa);
  run_for(h.pressure_ramp_s * 1.5);
  if (status().fault != FaultCode::None) {
    backend_->set_supply_pressure_target(0);
    hydraulics_ = HydraulicsState::Off;
    return std::string("fault while pressurising: ") + fault_name(status().fault);
  }
  if (!(status().supply_pressure_pa >= 0.95 * h.supply_pressure_pa)) {
    hydraulics_off();
    return "high pressure not reached: supply at " +
           std::to_string(status().supply_pressure_pa / 1e6) + " MPa";
  }
  hydraulics_ = HydraulicsState::High;
  return std::nullopt;
}

void RigSession::hydraulics_off() {
  post({StationCommandKind::Disarm});
  backend_->set_supply_pressure_target(0);
  if (hydraulics_ != HydraulicsState::Off) run_for(rig_.hydraulics.pressure_ramp_s * 1.5);
  hydraulics_ = HydraulicsState::Off;
}

RunOutcome RigSession::play(PlayRun& run, const std::function<void(double)>& progress) {
  StationCommand c{StationCommandKind::StartRun};
  c.run = &run;
  post(c);
  const auto n = static_cast<double>(run.samples());
  std::int64_t reported = -1;
  while (!run.finished()) {
    const std::int64_t done = run.progress.load(std::memory_order_acquire);
    const std::int64_t percent = static_cast<std::int64_t>(100.0 * static_cast<double>(done) / n);
    if (progress && percent != reported) {
      progress(static_cast<double>(done) / n);
      reported = percent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const RunOutcome outcome = run.outcome.load(std::memory_order_acquire);
  if (progress && outcome == RunOutcome::Completed) progress(1.0);
  // Let the fade back to hold finish before the next run is asked for.
  wait_rig_time(rig_.servo.arm_ramp_s + 0.5, [&] {
    const auto m = status().servo_mode;
    return m == control::servo::ServoMode::Hold || m == control::servo::ServoMode::Off;
  });
  return outcome;
}

void RigSession::stop() {
  post({StationCommandKind::Stop});
}

void RigSession::abort() {
  post({StationCommandKind::Abort});
}

void RigSession::reset() {
  hydraulics_off();
  runner_->clear_fault();  // the loop's miss flag, or a deadline fault would latch again at once
  post({StationCommandKind::Reset});
}

void RigSession::set_gains(const control::servo::ServoGains& gains) {
  StationCommand c{StationCommandKind::SetGains};
  c.gains = gains;
  post(c);
}

}  // namespace shake::daemon
