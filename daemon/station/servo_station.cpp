#include "daemon/station/servo_station.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/station/play_run.hpp"

namespace shake::daemon {

using control::servo::ServoMode;

using config::TripAction;

ServoStation::ServoStation(const config::RigConfig& rig, hal::Backend& backend, bool virtual_time)
    : rig_(rig),
      backend_(backend),
      virtual_time_(virtual_time),
      channels_(ChannelMap::from_config(rig)),
      actuators_(rig.actuator_count()),
      servo_(rig),
      safety_(rig),
      drive_(rig, servo_, safety_),
      open_loop_(rig, servo_, safety_) {
  command_.actuators = actuators_;
}

void ServoStation::wake() noexcept {
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

bool ServoStation::post(const StationCommand& command) noexcept {
  const bool queued = commands_.push(command);
  wake();
  return queued;
}

void ServoStation::request_stop() noexcept {
  stop_requests_.fetch_add(1, std::memory_order_acq_rel);
  wake();
}

void ServoStation::request_abort() noexcept {
  abort_requests_.fetch_add(1, std::memory_order_acq_rel);
  wake();
}

RunTicket ServoStation::ticket() const noexcept {
  return {stop_requests_.load(std::memory_order_acquire),
          abort_requests_.load(std::memory_order_acquire)};
}

bool ServoStation::offer_gains(const control::servo::ServoGains& gains) noexcept {
  const bool queued = gains_.push(gains);
  wake();
  return queued;
}

void ServoStation::take_requests() noexcept {
  const std::uint64_t aborts = abort_requests_.load(std::memory_order_acquire);
  if (aborts != aborts_seen_) {
    aborts_seen_ = aborts;
    if (open_loop_in_charge()) {
      open_loop_.abort();
    } else {
      drive_.abort();
    }
  }
  const std::uint64_t stops = stop_requests_.load(std::memory_order_acquire);
  if (stops != stops_seen_) {
    stops_seen_ = stops;
    if (open_loop_in_charge()) {
      open_loop_.stop();
    } else {
      drive_.stop();
    }
  }
  rt::Sequenced<control::servo::ServoGains> g;
  while (gains_.pop(g)) servo_.set_gains(g.value);
}

bool ServoStation::open_loop_in_charge() const noexcept {
  return servo_.mode() == ServoMode::OpenLoop;
}

void ServoStation::release() noexcept {
  released_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

bool ServoStation::busy(std::uint64_t tick) const noexcept {
  const ServoMode m = servo_.mode();
  return drive_.run() != nullptr || m == ServoMode::Drive || m == ServoMode::FadeOut ||
         m == ServoMode::Abort || m == ServoMode::OpenLoop || tick < keep_alive_until_ ||
         commands_.size() > 0 || gains_.size() > 0 ||
         stop_requests_.load(std::memory_order_acquire) != stops_seen_ ||
         abort_requests_.load(std::memory_order_acquire) != aborts_seen_;
}

void ServoStation::wait_while_idle(std::uint64_t tick) noexcept {
  for (;;) {
    // A stop, abort or gain change that finds nothing to act on is taken without a tick: in
    // virtual time the rig does not advance for it.
    if (!released_.load(std::memory_order_acquire) && drive_.run() == nullptr &&
        servo_.mode() == ServoMode::Off) {
      take_requests();
    }
    if (released_.load(std::memory_order_acquire) || busy(tick)) return;
    const std::uint32_t seen = wake_.load(std::memory_order_acquire);
    if (busy(tick) || released_.load(std::memory_order_acquire)) return;
    wake_.wait(seen, std::memory_order_acquire);
  }
}

void ServoStation::apply(const StationCommand& c, std::uint64_t tick) noexcept {
  switch (c.kind) {
    case StationCommandKind::Arm:
      drive_.arm();
      break;
    case StationCommandKind::Disarm:
      if (open_loop_in_charge()) {
        open_loop_.disarm();
      } else {
        drive_.disarm();
      }
      break;
    case StationCommandKind::StartRun:
      if (c.run == nullptr) break;
      if (c.run->ticket.aborts < aborts_seen_) {
        c.run->outcome.store(RunOutcome::Aborted, std::memory_order_release);
      } else if (c.run->ticket.stops < stops_seen_) {
        c.run->outcome.store(RunOutcome::Stopped, std::memory_order_release);
      } else if (!drive_.start(*c.run)) {
        c.run->outcome.store(RunOutcome::Aborted, std::memory_order_release);
      }
      break;
    case StationCommandKind::Reset:
      safety_.reset(causes());
      break;
    case StationCommandKind::KeepAlive:
      keep_alive_until_ = std::max(keep_alive_until_, c.until_tick);
      break;
    case StationCommandKind::SuspendIo:
      io_suspended_ = true;
      break;
    case StationCommandKind::ResumeIo:
      io_suspended_ = false;
      break;
    case StationCommandKind::OpenLoop:
      start_open_loop(c, tick);
      break;
  }
}

void ServoStation::start_open_loop(const StationCommand& c, std::uint64_t tick) noexcept {
  using Outcome = OpenLoopRecord::Outcome;
  if (c.ticket.aborts < aborts_seen_) {
    open_loop_.refuse(c, tick, Outcome::Aborted);
  } else if (c.ticket.stops < stops_seen_) {
    open_loop_.refuse(c, tick, Outcome::Stopped);
  } else if (drive_.run() != nullptr) {
    open_loop_.refuse(c, tick, Outcome::Refused);
  } else {
    open_loop_.start(c, tick);  // refused there too while a fault is latched, or not held/off
  }
}

void ServoStation::check_sensors(std::uint64_t tick) noexcept {
  const auto n = static_cast<std::size_t>(actuators_);
  control::safety::Readings r;
  r.displacement_m = std::span<const double>(sensors_.displacement_m.data(), n);
  r.pressure_pa = std::span<const double>(sensors_.pressure_pa.data(), n);
  r.acceleration_g = std::span<const double>(sensors_.acceleration_g.data(), n);
  r.valve = std::span<const double>(applied_.data(), n);
  r.supply_pa = sensors_.supply_pressure_pa;
  r.supply_target_pa = backend_.supply_pressure_target();
  r.estop_active = sensors_.estop_active;
  r.supply_ok = sensors_.supply_ok;
  take_action(safety_.check(r, servo_, tick, sensors_.time_s));
}

void ServoStation::latch_fault(FaultCode code, int actuator, std::uint64_t tick) noexcept {
  take_action(safety_.latch(code, actuator, tick, sensors_.time_s));
}

void ServoStation::take_action(std::optional<TripAction> action) noexcept {
  if (!action) return;  // nothing new latched, or nothing stronger
  if (open_loop_in_charge()) {
    open_loop_.trip(*action);
  } else {
    drive_.trip(*action);
  }
  if (*action == TripAction::HydraulicsOff) backend_.set_supply_pressure_target(0);
}

void ServoStation::push_sample(std::uint64_t tick) noexcept {
  SampleRecord r;
  r.tick = tick;
  r.time_s = sensors_.time_s;
  const PlayRun* run = drive_.run();
  r.run_id = run != nullptr ? run->id : 0;
  r.run_index = run != nullptr ? drive_.run_index() - 1 : -1;
  r.servo_mode = static_cast<std::uint8_t>(servo_.mode());
  r.fault = static_cast<std::uint8_t>(safety_.fault());
  r.supply_pressure_pa = static_cast<float>(sensors_.supply_pressure_pa);
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    r.displacement_m[k] = static_cast<float>(sensors_.displacement_m[k]);
    r.pressure_pa[k] = static_cast<float>(sensors_.pressure_pa[k]);
    r.acceleration_g[k] = static_cast<float>(sensors_.acceleration_g[k]);
    r.valve[k] = static_cast<float>(command_.valve[k]);
  }
  for (int c = 0; c < channels_.count; ++c) {
    const auto k = static_cast<std::size_t>(c);
    const auto& tel = servo_.telemetry(channels_.table[k]);
    const int dof = channels_.dof[k];
    r.drive_m[k] = static_cast<float>(tel.q_ref(dof));
    r.feedback_m[k] = static_cast<float>(tel.q(dof));
    r.response_g[k] = static_cast<float>(tel.a(dof) * channels_.response_scale[k]);
  }
  samples_.push(r);
}

void ServoStation::publish_status(std::uint64_t tick) noexcept {
  StationStatus s;
  s.tick = tick;
  s.time_s = sensors_.time_s;
  s.servo_mode = servo_.mode();
  s.fault = safety_.fault();
  s.fault_actuator = safety_.fault_actuator();
  s.supply_pressure_pa = sensors_.supply_pressure_pa;
  s.run_id = drive_.run() != nullptr ? drive_.run()->id : 0;
  s.run_index = drive_.run_index();
  for (int t = 0; t < servo_.tables(); ++t) {
    s.max_internal_pressure_pa =
        std::max(s.max_internal_pressure_pa, servo_.telemetry(t).internal_pressure_pa);
  }
  s.fault_record = safety_.record();
  s.last_warning = safety_.last_warning();
  s.warnings = safety_.warnings();
  s.supply_stage = safety_.monitor().supply_stage();
  s.margins = safety_.monitor().margins();
  s.open_loop = open_loop_.last();
  status_.publish(s);
}

StationStatus ServoStation::status() const noexcept {
  StationStatus s = status_.load();
  s.ticks_with_commands = commands_done_.load(std::memory_order_relaxed);
  return s;
}

rt::Pace ServoStation::wait_next_period() noexcept {
  if (io_suspended_) return {};
  const hal::PeriodWait w = backend_.wait_next_period();
  return {w.paced, w.waited, w.skipped};
}

void ServoStation::operator()(const rt::TickInfo& info) noexcept {
  if (virtual_time_) wait_while_idle(info.tick);
  loop_faulted_ = info.faulted;  // before the commands: a reset sees the loop as it is now
  // Stop and abort first: a run that the same tick would start is then judged by its ticket.
  take_requests();
  rt::Sequenced<StationCommand> c;
  std::uint64_t taken = 0;
  while (commands_.pop(c)) {
    apply(c.value, info.tick);
    ++taken;
  }

  // Suspended (a reset reconfiguring the backend): no I/O, the Io fault stays latched.
  io_failed_ = io_suspended_ || backend_.read(sensors_) != hal::IoStatus::Ok;
  if (io_failed_) latch_fault(FaultCode::Io, -1, info.tick);
  if (info.faulted) latch_fault(FaultCode::Deadline, -1, info.tick);

  const control::servo::SensorView view{
      std::span<const double>(sensors_.displacement_m.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.pressure_pa.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.acceleration_g.data(),
                              static_cast<std::size_t>(actuators_))};
  const std::span<double> valve(command_.valve.data(), static_cast<std::size_t>(actuators_));
  // The controller in charge: the valve commands of every actuator.
  if (open_loop_in_charge()) {
    open_loop_.tick(view, valve);
  } else {
    drive_.tick(view, valve);
  }
  // The monitor judges the readings with the law's fresh estimates; a bad reading latches as
  // a sensor fault before a command it made non-finite is blamed on the law.
  if (!io_failed_) check_sensors(info.tick);
  for (int i = 0; i < actuators_; ++i) {
    if (std::isfinite(valve[static_cast<std::size_t>(i)])) continue;
    latch_fault(FaultCode::ControlInvalid, i, info.tick);
    break;
  }
  // A trip of this tick that nulls the valves does so now, not one tick later.
  if (servo_.mode() == ServoMode::Off) std::fill(valve.begin(), valve.end(), 0.0);
  if (!io_suspended_ && backend_.write(command_) != hal::IoStatus::Ok) {
    io_failed_ = true;
    latch_fault(FaultCode::Io, -1, info.tick);
    // The station's answer to a failed write goes out in this tick, to every board that still
    // answers (valves null; the trip cut the supply, so pump and solenoid off): not a tick
    // later, and in virtual time an idle rig would have no later tick.
    std::fill(valve.begin(), valve.end(), 0.0);
    (void)backend_.write(command_);
  }
  std::copy(valve.begin(), valve.end(), applied_.begin());
  safety_.track(valve, info.tick, causes());

  // What the tick did, for the run being played and the offset being tested.
  drive_.record(view, valve, sensors_.supply_pressure_pa);
  open_loop_.record(info.tick, sensors_);
  push_sample(info.tick);
  publish_status(info.tick);
  // Counted once published: whoever waits on commands_done() then sees the effect in status()
  // (a reset's cleared fault), not the tick before it.
  if (taken > 0) commands_done_.fetch_add(taken, std::memory_order_release);
}

}  // namespace shake::daemon
