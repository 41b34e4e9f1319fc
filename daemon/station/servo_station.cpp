#include "daemon/station/servo_station.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/station/play_run.hpp"

namespace shake::daemon {

using control::servo::ServoMode;

using config::TripAction;
using control::safety::Trip;

namespace {
/// How strong an action is: a latched fault escalates only to a stronger one.
int strength(TripAction a) {
  return static_cast<int>(a);  // Indicate < Stop < Abort < HydraulicsOff
}
}  // namespace

ServoStation::ServoStation(const config::RigConfig& rig, hal::Backend& backend, bool virtual_time)
    : rig_(rig), backend_(backend), virtual_time_(virtual_time), servo_(rig), monitor_(rig) {
  actuators_ = rig.actuator_count();
  st_record_.store(record_);
  st_warning_.store(warning_);
  st_open_loop_.store(open_loop_);
  channels_ = std::min(static_cast<int>(rig.channels.size()), kMaxChannels);
  for (int c = 0; c < channels_; ++c) {
    channel_table_[static_cast<std::size_t>(c)] = rig.channels[static_cast<std::size_t>(c)].table;
    channel_dof_[static_cast<std::size_t>(c)] =
        static_cast<int>(rig.channels[static_cast<std::size_t>(c)].dof);
  }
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
    if (run_ != nullptr) end_run(RunOutcome::Aborted);
    // From Off there is nothing to ramp; a second abort does not restart the ramp.
    if (servo_.mode() != ServoMode::Off && servo_.mode() != ServoMode::Abort) servo_.abort();
  }
  const std::uint64_t stops = stop_requests_.load(std::memory_order_acquire);
  if (stops != stops_seen_) {
    stops_seen_ = stops;
    // The drive keeps playing while the servo fades it back to hold (record_run_sample ends
    // the run then): dropping it at once would freeze the command mid-motion and feed forward
    // one sample's velocity and acceleration for the whole fade.
    if (run_ != nullptr && servo_.mode() == ServoMode::Drive) servo_.fade_out();
    if (servo_.mode() == ServoMode::OpenLoop) {  // the offset fades out, then the servo holds
      open_loop_stopped_ = true;
      servo_.fade_out();
    }
  }
  rt::Sequenced<control::servo::ServoGains> g;
  while (gains_.pop(g)) servo_.set_gains(g.value);
}

void ServoStation::release() noexcept {
  released_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

bool ServoStation::busy(std::uint64_t tick) const noexcept {
  const ServoMode m = servo_.mode();
  return run_ != nullptr || m == ServoMode::Drive || m == ServoMode::FadeOut ||
         m == ServoMode::Abort || m == ServoMode::OpenLoop || tick < keep_alive_until_ || commands_.size() > 0 ||
         gains_.size() > 0 || stop_requests_.load(std::memory_order_acquire) != stops_seen_ ||
         abort_requests_.load(std::memory_order_acquire) != aborts_seen_;
}

void ServoStation::wait_while_idle(std::uint64_t tick) noexcept {
  for (;;) {
    // A stop, abort or gain change that finds nothing to act on is taken without a tick: in
    // virtual time the rig does not advance for it.
    if (!released_.load(std::memory_order_acquire) && run_ == nullptr &&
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
      if (fault_ == FaultCode::None && servo_.mode() == ServoMode::Off) servo_.arm();
      break;
    case StationCommandKind::Disarm:
      if (run_ != nullptr) end_run(RunOutcome::Aborted);
      if (servo_.mode() == ServoMode::OpenLoop) open_loop_cut_ = true;
      // An abort ramp in progress finishes (50 ms, to Off): `abort` then `hydraulics off`
      // must not snap the valves shut. Faults that need null at once disarm directly.
      if (servo_.mode() != ServoMode::Abort) servo_.disarm();
      break;
    case StationCommandKind::StartRun:
      if (c.run == nullptr) break;
      if (c.run->ticket.aborts < aborts_seen_) {
        c.run->outcome.store(RunOutcome::Aborted, std::memory_order_release);
      } else if (c.run->ticket.stops < stops_seen_) {
        c.run->outcome.store(RunOutcome::Stopped, std::memory_order_release);
      } else if (run_ != nullptr || fault_ != FaultCode::None || servo_.mode() != ServoMode::Hold) {
        c.run->outcome.store(RunOutcome::Aborted, std::memory_order_release);
      } else {
        run_ = c.run;
        run_index_ = 0;
        servo_.start_drive();
      }
      break;
    case StationCommandKind::Reset:
      clear_fault();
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
  OpenLoopRecord r;
  r.serial = open_loop_.serial + 1;
  r.actuator = c.actuator;
  r.offset = c.offset;
  r.start_tick = tick;
  r.end_tick = tick;
  if (c.ticket.aborts < aborts_seen_) {
    r.outcome = Outcome::Aborted;
  } else if (c.ticket.stops < stops_seen_) {
    r.outcome = Outcome::Stopped;
  } else if (run_ != nullptr || fault_ != FaultCode::None ||
             !servo_.open_loop(c.actuator, c.offset, c.ticks)) {
    r.outcome = Outcome::Refused;
  } else {
    r.outcome = Outcome::Pending;
    open_loop_active_ = true;
    open_loop_stopped_ = false;
    open_loop_cut_ = false;
    // The table whose force fight the offset raises: the last one starting at or before it.
    const auto& model = servo_.model();
    open_loop_table_ = 0;
    for (int t = 0; t < model.tables; ++t) {
      if (model.offset[static_cast<std::size_t>(t)] <= c.actuator) open_loop_table_ = t;
    }
  }
  open_loop_ = r;  // the readings are taken after this tick's read (track_open_loop)
}

void ServoStation::end_open_loop_near_limits(std::size_t actuator) noexcept {
  using Ended = OpenLoopRecord::Ended;
  if (open_loop_stopped_ || open_loop_.ended != Ended::Time) return;  // fading out already
  constexpr double kFraction = 0.5;
  const auto& safety = rig_.safety;
  // Judged on what the offset added: a fight left over from before (the job lets the hold
  // settle first) must not end the offset before it began.
  const double fight_now = monitor_.force_fight(open_loop_table_);
  const double fight_limit = safety.force_fight_pa.limit;
  // Never above three quarters of the trip: a fight left high ends the offset at once.
  const double end_at = std::min(
      std::max(kFraction * fight_limit, open_loop_fight_start_ + 0.2 * fight_limit),
      0.75 * fight_limit);
  const bool fight = fight_now >= end_at;
  const bool pressure =
      std::abs(sensors_.pressure_pa[actuator]) >= kFraction * safety.actuator_pressure_pa.limit;
  if (!fight && !pressure) return;
  open_loop_.ended = fight ? Ended::ForceFight : Ended::LoadPressure;
  servo_.fade_out();
}

void ServoStation::track_open_loop(std::uint64_t tick) noexcept {
  if (!open_loop_active_) return;
  using Outcome = OpenLoopRecord::Outcome;
  const auto a = static_cast<std::size_t>(open_loop_.actuator);
  const double x = sensors_.displacement_m[a];
  const double p = sensors_.pressure_pa[a];
  if (open_loop_.start_tick == tick) {
    open_loop_.displacement_start_m = x;
    open_loop_.pressure_start_pa = p;
    open_loop_fight_start_ = monitor_.force_fight(open_loop_table_);
  }
  const ServoMode m = servo_.mode();
  const bool ended_here = (m == ServoMode::Hold || m == ServoMode::Off) && !open_loop_cut_;
  if (m == ServoMode::OpenLoop || ended_here) {
    // This tick's output was open loop still (the mode after it is entered at the end of its
    // last tick).
    open_loop_.displacement_end_m = x;
    open_loop_.pressure_end_pa = p;
    for (int t = 0; t < servo_.tables(); ++t) {
      open_loop_.max_internal_pressure_pa =
          std::max(open_loop_.max_internal_pressure_pa, servo_.telemetry(t).internal_pressure_pa);
    }
  }
  if (m == ServoMode::OpenLoop) {
    end_open_loop_near_limits(a);
    return;
  }
  open_loop_active_ = false;
  open_loop_.end_tick = tick;
  if (fault_ != FaultCode::None) {
    open_loop_.outcome = Outcome::Faulted;
  } else if (open_loop_cut_ || m == ServoMode::Abort) {
    open_loop_.outcome = Outcome::Aborted;  // an abort's ramp, or hydraulics off
  } else {
    open_loop_.outcome = open_loop_stopped_ ? Outcome::Stopped : Outcome::Completed;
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
  monitor_.update(r, servo_);
  if (const Trip* t = monitor_.trip()) latch_fault(*t, tick);
  if (const Trip* w = monitor_.warning()) {
    warn(*w, tick);
  } else {
    warned_last_tick_ = false;
  }
}

void ServoStation::latch_fault(FaultCode code, int actuator, std::uint64_t tick) noexcept {
  Trip t;
  t.code = code;
  t.action = TripAction::Abort;
  t.actuator = static_cast<std::int16_t>(actuator);
  if (actuator >= 0) t.candidates = 1u << static_cast<unsigned>(actuator);
  latch_fault(t, tick);
}

void ServoStation::latch_fault(const Trip& trip, std::uint64_t tick) noexcept {
  if (fault_ != FaultCode::None) {
    // Latched already: only a stronger action is taken (a stop that a sensor fault or the
    // e-stop overtakes); the record keeps the first cause.
    if (strength(trip.action) <= strength(record_.trip.action)) return;
    record_.escalated_by = trip.code;
  } else {
    fault_ = trip.code;
    fault_actuator_ = trip.actuator;
    record_ = FaultRecord{};
    record_.trip = trip;
    record_.tick = tick;
    record_.time_s = sensors_.time_s;
    safety_events_.push(record_);
  }
  if (trip.action == TripAction::Stop) {
    // Fade to hold in closed loop; a run plays on through the fade and ends as Faulted.
    servo_.fade_out();
    record_.trip.action = trip.action;
    return;
  }
  if (run_ != nullptr) end_run(RunOutcome::Faulted);
  if (servo_.mode() == ServoMode::OpenLoop) open_loop_cut_ = true;
  // The fastest safe stop: valve outputs null in this very tick (docs/safety.md, "The safety
  // monitor": it stops shorter than the 50 ms ramp or closed-loop braking on the simulated
  // rig).
  servo_.disarm();
  if (trip.action == TripAction::HydraulicsOff) backend_.set_supply_pressure_target(0);
  record_.trip.action = trip.action;
}

void ServoStation::warn(const Trip& trip, std::uint64_t tick) noexcept {
  const bool same = warned_last_tick_ && trip.code == warning_.trip.code &&
                    trip.actuator == warning_.trip.actuator && trip.table == warning_.trip.table &&
                    trip.dof == warning_.trip.dof;
  warned_last_tick_ = true;
  if (same) return;  // the same crossing goes on: one warning for it
  warning_ = FaultRecord{};
  warning_.trip = trip;
  warning_.tick = tick;
  warning_.time_s = sensors_.time_s;
  ++warnings_;
  safety_events_.push(warning_);
}

void ServoStation::clear_fault() noexcept {
  if (fault_ == FaultCode::None || cause_present()) return;
  fault_ = FaultCode::None;
  fault_actuator_ = -1;
  record_ = FaultRecord{};
}

void ServoStation::track_fault(std::uint64_t tick) noexcept {
  if (fault_ == FaultCode::None) return;
  const auto t = static_cast<std::int64_t>(tick);
  if (record_.null_tick < 0 &&
      std::all_of(command_.valve.begin(), command_.valve.begin() + actuators_,
                  [](double u) { return u == 0.0; })) {
    record_.null_tick = t;
  }
  if (record_.rest_tick < 0 && monitor_.at_rest()) {
    // at_rest() has held for kRestTicks: the rest began that many ticks ago, after the latch.
    const auto since = static_cast<std::int64_t>(control::safety::SafetyMonitor::kRestTicks - 1);
    record_.rest_tick = std::max(static_cast<std::int64_t>(record_.tick), t - since);
  }
  record_.cause_present = cause_present();
}

bool ServoStation::cause_present() const noexcept {
  switch (fault_) {
    case FaultCode::None:
      return false;
    case FaultCode::Io:
      return io_failed_;
    case FaultCode::Deadline:
      return loop_faulted_;
    case FaultCode::ControlInvalid:  // a law at null cannot be tested: gone with the valves
      return false;
    default:  // the monitor's tests, as of the last tick
      return monitor_.cause_present(record_.trip);
  }
}

void ServoStation::end_run(RunOutcome outcome) noexcept {
  // A run that ends while a fault is latched (a stop trip fading it out) ends Faulted.
  if (fault_ != FaultCode::None) outcome = RunOutcome::Faulted;
  run_->outcome.store(outcome, std::memory_order_release);
  run_ = nullptr;
}

bool ServoStation::stopping() const noexcept {
  // A run plays in Drive; only a stop fades it out (or leaves it in Hold once faded), since a
  // run that ends, aborts or faults is let go at once.
  const ServoMode m = servo_.mode();
  return run_ != nullptr && (m == ServoMode::FadeOut || m == ServoMode::Hold);
}

void ServoStation::record_run_sample() noexcept {
  const double g = rig_.gravity_mps2;
  const auto i = static_cast<Eigen::Index>(run_index_);
  for (int c = 0; c < channels_; ++c) {
    const auto& tel = servo_.telemetry(channel_table_[static_cast<std::size_t>(c)]);
    const int dof = channel_dof_[static_cast<std::size_t>(c)];
    run_->response_g(i, c) = tel.a(dof) / g;
    run_->feedback_m(i, c) = tel.q(dof);
  }
  ++run_index_;
  run_->progress.store(run_index_, std::memory_order_release);
  if (run_index_ >= run_->samples()) {
    const bool stopped = stopping();
    end_run(stopped ? RunOutcome::Stopped : RunOutcome::Completed);
    if (!stopped) servo_.fade_out();
  } else if (stopping() && servo_.mode() == ServoMode::Hold) {
    end_run(RunOutcome::Stopped);  // faded back to hold
  }
}

void ServoStation::push_sample(std::uint64_t tick) noexcept {
  SampleRecord r;
  r.tick = tick;
  r.time_s = sensors_.time_s;
  r.run_id = run_ != nullptr ? run_->id : 0;
  r.run_index = run_ != nullptr ? run_index_ - 1 : -1;
  r.servo_mode = static_cast<std::uint8_t>(servo_.mode());
  r.fault = static_cast<std::uint8_t>(fault_);
  r.supply_pressure_pa = static_cast<float>(sensors_.supply_pressure_pa);
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    r.displacement_m[k] = static_cast<float>(sensors_.displacement_m[k]);
    r.pressure_pa[k] = static_cast<float>(sensors_.pressure_pa[k]);
    r.acceleration_g[k] = static_cast<float>(sensors_.acceleration_g[k]);
    r.valve[k] = static_cast<float>(command_.valve[k]);
  }
  for (int c = 0; c < channels_; ++c) {
    const auto k = static_cast<std::size_t>(c);
    const auto& tel = servo_.telemetry(channel_table_[k]);
    const int dof = channel_dof_[k];
    r.drive_m[k] = static_cast<float>(tel.q_ref(dof));
    r.feedback_m[k] = static_cast<float>(tel.q(dof));
    r.response_g[k] = static_cast<float>(tel.a(dof) / rig_.gravity_mps2);
  }
  samples_.push(r);
}

void ServoStation::publish_status(std::uint64_t tick) noexcept {
  double internal = 0;
  for (int t = 0; t < servo_.tables(); ++t) {
    internal = std::max(internal, servo_.telemetry(t).internal_pressure_pa);
  }
  st_tick_.store(tick, std::memory_order_relaxed);
  st_time_.store(sensors_.time_s, std::memory_order_relaxed);
  st_mode_.store(static_cast<std::uint8_t>(servo_.mode()), std::memory_order_relaxed);
  st_fault_.store(static_cast<std::uint8_t>(fault_), std::memory_order_relaxed);
  st_fault_actuator_.store(fault_actuator_, std::memory_order_relaxed);
  st_supply_.store(sensors_.supply_pressure_pa, std::memory_order_relaxed);
  st_run_id_.store(run_ != nullptr ? run_->id : 0, std::memory_order_relaxed);
  st_run_index_.store(run_index_, std::memory_order_relaxed);
  st_record_.store(record_);
  st_warning_.store(warning_);
  st_warnings_.store(warnings_, std::memory_order_relaxed);
  st_margins_.store(monitor_.margins());
  st_open_loop_.store(open_loop_);
  st_supply_stage_.store(static_cast<std::uint8_t>(monitor_.supply_stage()),
                         std::memory_order_relaxed);
  st_internal_.store(internal, std::memory_order_release);
}

StationStatus ServoStation::status() const noexcept {
  StationStatus s;
  s.max_internal_pressure_pa = st_internal_.load(std::memory_order_acquire);
  s.tick = st_tick_.load(std::memory_order_relaxed);
  s.time_s = st_time_.load(std::memory_order_relaxed);
  s.servo_mode = static_cast<ServoMode>(st_mode_.load(std::memory_order_relaxed));
  s.fault = static_cast<FaultCode>(st_fault_.load(std::memory_order_relaxed));
  s.fault_actuator = st_fault_actuator_.load(std::memory_order_relaxed);
  s.supply_pressure_pa = st_supply_.load(std::memory_order_relaxed);
  s.run_id = st_run_id_.load(std::memory_order_relaxed);
  s.run_index = st_run_index_.load(std::memory_order_relaxed);
  s.ticks_with_commands = commands_done_.load(std::memory_order_relaxed);
  s.fault_record = st_record_.load();
  s.last_warning = st_warning_.load();
  s.warnings = st_warnings_.load(std::memory_order_relaxed);
  s.margins = st_margins_.load();
  s.open_loop = st_open_loop_.load();
  s.supply_stage = static_cast<SupplyStage>(st_supply_stage_.load(std::memory_order_relaxed));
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

  if (run_ != nullptr) run_->drive.command_at(run_index_, rig_command_);
  const control::servo::SensorView view{
      std::span<const double>(sensors_.displacement_m.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.pressure_pa.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.acceleration_g.data(),
                              static_cast<std::size_t>(actuators_))};
  const std::span<double> valve(command_.valve.data(), static_cast<std::size_t>(actuators_));
  servo_.tick(view, rig_command_, valve);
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
  }
  std::copy(valve.begin(), valve.end(), applied_.begin());
  track_fault(info.tick);

  if (run_ != nullptr) record_run_sample();
  track_open_loop(info.tick);
  push_sample(info.tick);
  publish_status(info.tick);
  // Counted once published: whoever waits on commands_done() then sees the effect in status()
  // (a reset's cleared fault), not the tick before it.
  if (taken > 0) commands_done_.fetch_add(taken, std::memory_order_release);
}

}  // namespace shake::daemon
