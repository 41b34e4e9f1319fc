#include "daemon/station/rig_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "hal/comedi_emulation.hpp"
#include "hal/make_backend.hpp"

namespace shake::daemon {

using control::servo::ServoMode;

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
  if (virtual_time && rig.backend.kind != config::BackendKind::Sim &&
      !hal::comedi_boards_emulated()) {
    throw std::runtime_error(
        "--virtual-time needs the simulated backend (backend.kind: sim) or the emulated "
        "boards (tests/emulated-rig.sh)");
  }
  backend_ = hal::make_backend(rig_);
  if (auto error = backend_->configure(rig_)) throw std::runtime_error(*error);
  station_ = std::make_unique<ServoStation>(rig_, *backend_, virtual_time_);
  rt::RunnerOptions options = rt::RunnerOptions::from_rig(rig_, virtual_time_);
  if (backend_->paces()) options.pacer = station_.get();  // pacing: daq, the board's scan clock
  runner_ = std::make_unique<rt::RtRunner<ServoStation>>(options, *station_);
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
  if (status().servo_mode != ServoMode::Off) {
    request_abort();
    wait_rig_time(1.0, [&] { return status().servo_mode == ServoMode::Off; });
  }
  hydraulics_off();
  station_->release();
  runner_->stop();
  backend_->deactivate();
  started_ = false;
}

std::optional<RunOutcome> RigSession::cancellation(const RunTicket& ticket) const {
  const RunTicket now = station_->ticket();
  if (now.aborts > ticket.aborts) return RunOutcome::Aborted;
  if (now.stops > ticket.stops) return RunOutcome::Stopped;
  return std::nullopt;
}

HydraulicsState RigSession::hydraulics() const {
  if (!(backend_->supply_pressure_target() > 0.0)) return HydraulicsState::Off;
  return hydraulics_.load();
}

void RigSession::cut_supply() {
  backend_->set_supply_pressure_target(0);
}

void RigSession::post(const StationCommand& c) {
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
  // The wall clock only catches a stalled servo thread: no tick for kStalled. A bound on the
  // whole wait's wall time would misjudge a virtual-time rig that runs slower than the wall
  // (a sanitizer build on a loaded machine) as stalled.
  constexpr std::chrono::seconds kStalled{5};
  std::uint64_t last_tick = status().tick;
  auto last_progress = std::chrono::steady_clock::now();
  while (!done()) {
    const StationStatus now = status();
    if (now.time_s - start >= seconds) return done();
    const auto wall = std::chrono::steady_clock::now();
    if (now.tick != last_tick) {
      last_tick = now.tick;
      last_progress = wall;
    } else if (wall - last_progress > kStalled) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

bool RigSession::run_for(double seconds, const std::function<bool()>& stop) {
  const auto ticks = static_cast<std::uint64_t>(std::ceil(seconds * rig_.fs_hz));
  const std::uint64_t until = status().tick + ticks;
  StationCommand keep{StationCommandKind::KeepAlive};
  keep.until_tick = until;
  post(keep);
  // status().tick is the index of the last tick run; the station goes idle after tick until-1.
  bool stopped = false;
  wait_rig_time(seconds + 1.0, [&] {
    stopped = stop && stop();
    return stopped || status().tick + 1 >= until;
  });
  return !stopped;
}

namespace {
HydraulicsOn hydraulics_failed(std::string message) {
  return HydraulicsOn{HydraulicsOn::Result::Failed, std::move(message)};
}
}  // namespace

HydraulicsOn RigSession::low_stage(const RunTicket& ticket) {
  if (status().fault != FaultCode::None) {
    return hydraulics_failed(std::string("fault latched (") + fault_name(status().fault) +
                             "): reset first");
  }
  const auto cancelled = [&] { return cancellation(ticket).has_value(); };
  const auto& h = rig_.hydraulics;
  backend_->set_supply_pressure_target(h.low_pressure_pa);
  hydraulics_ = HydraulicsState::Low;
  if (!run_for(h.pressure_ramp_s + h.low_to_high_delay_s, cancelled)) return cancel_pressure();
  if (!(status().supply_pressure_pa >= 0.9 * h.low_pressure_pa)) {  // NaN: not reached
    cut_supply();
    hydraulics_ = HydraulicsState::Off;
    return hydraulics_failed("low pressure not reached: supply at " +
                             std::to_string(status().supply_pressure_pa / 1e6) + " MPa");
  }
  return {HydraulicsOn::Result::Reached, ""};
}

HydraulicsOn RigSession::cancel_pressure() {
  cut_supply();
  depressurise();
  return HydraulicsOn{HydraulicsOn::Result::Cancelled, "cancelled while pressurising"};
}

HydraulicsOn RigSession::hydraulics_low(const RunTicket& ticket) {
  return low_stage(ticket);  // the servo stays off: valves at null
}

HydraulicsOn RigSession::hydraulics_on(const RunTicket& ticket) {
  const auto failed = hydraulics_failed;
  const auto cancelled = [&] { return cancellation(ticket).has_value(); };
  const auto cancel = [&] { return cancel_pressure(); };
  const auto& h = rig_.hydraulics;
  if (HydraulicsOn low = low_stage(ticket); low.result != HydraulicsOn::Result::Reached) return low;
  // The servo takes over at low pressure, so that the table holds while the pressure rises.
  post({StationCommandKind::Arm});
  if (cancelled()) return cancel();
  backend_->set_supply_pressure_target(h.supply_pressure_pa);
  if (!run_for(h.pressure_ramp_s * 1.5, cancelled)) return cancel();
  if (status().fault != FaultCode::None) {
    cut_supply();
    hydraulics_ = HydraulicsState::Off;
    return failed(std::string("fault while pressurising: ") + fault_name(status().fault));
  }
  if (!(status().supply_pressure_pa >= 0.95 * h.supply_pressure_pa)) {
    hydraulics_off();
    return failed("high pressure not reached: supply at " +
                  std::to_string(status().supply_pressure_pa / 1e6) + " MPa");
  }
  hydraulics_ = HydraulicsState::High;
  return {HydraulicsOn::Result::Reached, ""};
}

void RigSession::depressurise() {
  // An abort ramp in progress finishes first (the station lets Disarm wait for it).
  post({StationCommandKind::Disarm});
  cut_supply();
  if (hydraulics_ != HydraulicsState::Off) run_for(rig_.hydraulics.pressure_ramp_s * 1.5);
  hydraulics_ = HydraulicsState::Off;
}

void RigSession::hydraulics_off() {
  depressurise();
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
  // Let the fade back to hold (or an abort ramp) finish before the next run is asked for.
  wait_rig_time(rig_.servo.arm_ramp_s + 0.5, [&] {
    const auto m = status().servo_mode;
    return m == ServoMode::Hold || m == ServoMode::Off;
  });
  return outcome;
}

std::shared_ptr<const RunTarget> RigSession::run_target() const {
  const std::lock_guard lock(target_mutex_);
  return target_;
}

PlayResult RigSession::play(RunKind kind, const Eigen::MatrixXd& drive_m, const RunTicket& ticket,
                            const std::function<void(double)>& progress,
                            const Eigen::MatrixXd* target_g) {
  PlayResult result;
  if (const auto cancelled = cancellation(ticket)) {
    // Refused before a run is built; the station would refuse it by its ticket as well.
    result.outcome = *cancelled;
    result.response_g = Eigen::MatrixXd::Zero(drive_m.rows(), drive_m.cols());
    result.feedback_m = result.response_g;
    return result;
  }
  auto run = std::make_unique<PlayRun>(next_run_id_.fetch_add(1), kind, drive_m, rig_, ticket);
  if (target_g != nullptr && target_g->rows() == drive_m.rows() &&
      target_g->cols() == drive_m.cols()) {
    auto target = std::make_shared<RunTarget>(RunTarget{run->id, target_g->cast<float>()});
    const std::lock_guard lock(target_mutex_);
    target_ = std::move(target);
  }
  result.outcome = play(*run, progress);
  {
    const std::lock_guard lock(target_mutex_);
    target_.reset();
  }
  result.samples_played = run->progress.load(std::memory_order_acquire);
  result.response_g = std::move(run->response_g);
  result.feedback_m = std::move(run->feedback_m);
  result.actuators = std::move(run->actuators);
  fill_actuator_command(result.actuators, rig_, result.actuators.rows_for(result.samples_played));
  return result;
}

OpenLoopRecord RigSession::open_loop(int actuator, double offset, double seconds,
                                     const RunTicket& ticket) {
  // The hold settles first: the force fight a previous offset left relaxes under the servo's
  // force balance, so that this one starts from the rig at rest (up to 2 s of rig time).
  // (With the servo off nothing relaxes it: the station judges the offset on what it adds.)
  const double settled = 0.1 * rig_.safety.force_fight_pa.limit;
  if (status().servo_mode == ServoMode::Hold) {
    run_for(kOpenLoopSettleS, [&] {
      return cancellation(ticket).has_value() || status().max_internal_pressure_pa < settled;
    });
  }
  const std::uint64_t serial = status().open_loop.serial;
  StationCommand c{StationCommandKind::OpenLoop};
  c.actuator = actuator;
  c.offset = offset;
  c.ticks = std::max<std::int64_t>(1, std::llround(seconds * rig_.fs_hz));
  c.ticket = ticket;
  post(c);
  const auto ended = [&] {
    const OpenLoopRecord r = status().open_loop;
    return r.serial > serial && r.outcome != OpenLoopRecord::Outcome::Pending;
  };
  // The offset, its fade-out and an abort ramp are well inside a second more.
  wait_rig_time(seconds + 1.0, ended);
  OpenLoopRecord r = status().open_loop;
  if (!ended()) {  // a stalled servo thread: it must not come back to an offset still open
    request_abort();
    r.outcome = OpenLoopRecord::Outcome::Pending;
  }
  return r;
}

std::optional<std::string> RigSession::reset() {
  hydraulics_off();
  // Error, or Unconfigured after a reconfigure that failed: try again.
  if (backend_->state() != hal::State::Active) {
    // The servo thread stops calling the backend (post() returns once it has taken the
    // command), so that configure() has it to itself.
    post({StationCommandKind::SuspendIo});
    std::optional<std::string> error;
    {
      const std::lock_guard lock(backend_mutex_);
      error = backend_->configure(rig_);
      if (!error) error = backend_->activate();
    }
    post({StationCommandKind::ResumeIo});
    if (error) return "the backend is still failing: " + *error;
  }
  runner_->clear_fault();  // the loop's miss flag, or a deadline fault would latch again at once
  post({StationCommandKind::Reset});
  return std::nullopt;
}

std::string RigSession::backend_error() const {
  const std::lock_guard lock(backend_mutex_);
  return backend_->last_error();
}

}  // namespace shake::daemon
