#include "daemon/station/servo_station.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/station/play_run.hpp"

namespace shake::daemon {

using control::servo::ServoMode;

const char* fault_name(FaultCode code) {
  switch (code) {
    case FaultCode::None:
      return "none";
    case FaultCode::SensorInvalid:
      return "sensor_invalid";
    case FaultCode::StrokeLimit:
      return "stroke_limit";
    case FaultCode::SupplyLoss:
      return "supply_loss";
    case FaultCode::Io:
      return "io_error";
    case FaultCode::Deadline:
      return "deadline";
    case FaultCode::ControlInvalid:
      return "control_invalid";
  }
  return "?";
}

namespace {
// An actuator this close to its end of stroke trips the servo (fraction of half stroke).
constexpr double kStrokeTrip = 0.95;
// Under servo control, supply below this fraction of the low-pressure stage is a supply loss.
constexpr double kSupplyLossFraction = 0.5;
}  // namespace

ServoStation::ServoStation(const config::RigConfig& rig, hal::Backend& backend, bool virtual_time)
    : rig_(rig), backend_(backend), virtual_time_(virtual_time), servo_(rig) {
  actuators_ = rig.actuator_count();
  int i = 0;
  for (const auto& t : rig.tables) {
    for (const auto& a : t.actuators) half_stroke_[static_cast<std::size_t>(i++)] = a.stroke_m / 2;
  }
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
         m == ServoMode::Abort || tick < keep_alive_until_ || commands_.size() > 0 ||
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

void ServoStation::apply(const StationCommand& c) noexcept {
  switch (c.kind) {
    case StationCommandKind::Arm:
      if (fault_ == FaultCode::None && servo_.mode() == ServoMode::Off) servo_.arm();
      break;
    case StationCommandKind::Disarm:
      if (run_ != nullptr) end_run(RunOutcome::Aborted);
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
      } else if (run_ != nullptr || fault_ != FaultCode::None ||
                 servo_.mode() != ServoMode::Hold) {
        c.run->outcome.store(RunOutcome::Aborted, std::memory_order_release);
      } else {
        run_ = c.run;
        run_index_ = 0;
        servo_.start_drive();
      }
      break;
    case StationCommandKind::Reset:
      fault_ = FaultCode::None;
      fault_actuator_ = -1;
      break;
    case StationCommandKind::KeepAlive:
      keep_alive_until_ = std::max(keep_alive_until_, c.until_tick);
      break;
  }
}

FaultCode ServoStation::check_sensors(int& actuator) const noexcept {
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    actuator = i;
    if (!std::isfinite(sensors_.displacement_m[k]) || !std::isfinite(sensors_.pressure_pa[k]) ||
        !std::isfinite(sensors_.acceleration_g[k])) {
      return FaultCode::SensorInvalid;
    }
    if (servo_.mode() != ServoMode::Off &&
        std::abs(sensors_.displacement_m[k]) > kStrokeTrip * half_stroke_[k]) {
      return FaultCode::StrokeLimit;
    }
  }
  actuator = -1;
  // Written so that an unreadable (NaN) supply pressure counts as lost, not as fine.
  if (servo_.mode() != ServoMode::Off &&
      !(sensors_.supply_pressure_pa >= kSupplyLossFraction * rig_.hydraulics.low_pressure_pa)) {
    return FaultCode::SupplyLoss;
  }
  return FaultCode::None;
}

void ServoStation::latch_fault(FaultCode code, int actuator) noexcept {
  if (fault_ != FaultCode::None) return;
  fault_ = code;
  fault_actuator_ = actuator;
  if (run_ != nullptr) end_run(RunOutcome::Faulted);
  // With readings (or a control law) that cannot be trusted, null at once. Otherwise ramp
  // the last valve commands to null: the table decelerates instead of reversing.
  if (code == FaultCode::SensorInvalid || code == FaultCode::Io ||
      code == FaultCode::ControlInvalid) {
    servo_.disarm();
  } else {
    servo_.abort();
  }
}

void ServoStation::end_run(RunOutcome outcome) noexcept {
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
  return s;
}

void ServoStation::operator()(const rt::TickInfo& info) noexcept {
  if (virtual_time_) wait_while_idle(info.tick);
  // Stop and abort first: a run that the same tick would start is then judged by its ticket.
  take_requests();
  rt::Sequenced<StationCommand> c;
  while (commands_.pop(c)) {
    apply(c.value);
    commands_done_.fetch_add(1, std::memory_order_release);
  }

  if (backend_.read(sensors_) != hal::IoStatus::Ok) {
    latch_fault(FaultCode::Io, -1);
  } else if (fault_ == FaultCode::None) {
    int actuator = -1;
    const FaultCode f = check_sensors(actuator);
    if (f != FaultCode::None) latch_fault(f, actuator);
  }
  if (info.faulted) latch_fault(FaultCode::Deadline, -1);

  if (run_ != nullptr) run_->drive.command_at(run_index_, rig_command_);
  const control::servo::SensorView view{
      std::span<const double>(sensors_.displacement_m.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.pressure_pa.data(), static_cast<std::size_t>(actuators_)),
      std::span<const double>(sensors_.acceleration_g.data(),
                              static_cast<std::size_t>(actuators_))};
  const std::span<double> valve(command_.valve.data(), static_cast<std::size_t>(actuators_));
  servo_.tick(view, rig_command_, valve);
  for (int i = 0; i < actuators_; ++i) {
    if (std::isfinite(valve[static_cast<std::size_t>(i)])) continue;
    std::fill(valve.begin(), valve.end(), 0.0);
    latch_fault(FaultCode::ControlInvalid, i);
    break;
  }
  if (backend_.write(command_) != hal::IoStatus::Ok) latch_fault(FaultCode::Io, -1);

  if (run_ != nullptr) record_run_sample();
  push_sample(info.tick);
  publish_status(info.tick);
}

}  // namespace shake::daemon
