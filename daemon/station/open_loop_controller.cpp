#include "daemon/station/open_loop_controller.hpp"

#include <algorithm>
#include <cmath>

namespace shake::daemon {

using config::TripAction;
using control::servo::ServoMode;

OpenLoopController::OpenLoopController(const config::RigConfig& rig,
                                       control::servo::ServoController& law,
                                       const SafetySupervisor& safety)
    : limits_(rig.safety), law_(law), safety_(safety) {}

OpenLoopRecord OpenLoopController::begin_record(const StationCommand& c,
                                                std::uint64_t tick) const noexcept {
  OpenLoopRecord r;
  r.serial = record_.serial + 1;
  r.actuator = c.actuator;
  r.offset = c.offset;
  r.start_tick = tick;
  r.end_tick = tick;
  return r;
}

void OpenLoopController::refuse(const StationCommand& c, std::uint64_t tick,
                                OpenLoopRecord::Outcome why) noexcept {
  OpenLoopRecord r = begin_record(c, tick);
  r.outcome = why;
  record_ = r;
}

void OpenLoopController::start(const StationCommand& c, std::uint64_t tick) noexcept {
  OpenLoopRecord r = begin_record(c, tick);
  if (safety_.latched() || !law_.open_loop(c.actuator, c.offset, c.ticks)) {
    r.outcome = OpenLoopRecord::Outcome::Refused;
  } else {
    r.outcome = OpenLoopRecord::Outcome::Pending;
    active_ = true;
    stopped_ = false;
    cut_ = false;
    // The table whose force fight the offset raises: the last one starting at or before it.
    const auto& model = law_.model();
    table_ = 0;
    for (int t = 0; t < model.tables; ++t) {
      if (model.offset[static_cast<std::size_t>(t)] <= c.actuator) table_ = t;
    }
  }
  record_ = r;  // the readings are taken after this tick's read (record())
}

void OpenLoopController::stop() noexcept {
  if (law_.mode() != ServoMode::OpenLoop) return;
  stopped_ = true;  // the offset fades out, then the law holds
  law_.fade_out();
}

void OpenLoopController::abort() noexcept {
  law_.abort();
}

void OpenLoopController::disarm() noexcept {
  if (law_.mode() == ServoMode::OpenLoop) cut_ = true;
  if (law_.mode() != ServoMode::Abort) law_.disarm();
}

void OpenLoopController::trip(TripAction action) noexcept {
  if (action == TripAction::Stop) {
    law_.fade_out();  // the offset fades out; the outcome is Faulted
    return;
  }
  if (law_.mode() == ServoMode::OpenLoop) cut_ = true;
  law_.disarm();  // null in this very tick
}

void OpenLoopController::tick(const control::servo::SensorView& sensors,
                              std::span<double> valve) noexcept {
  law_.tick(sensors, no_command_, valve);
}

void OpenLoopController::end_near_limits(std::size_t actuator,
                                         const hal::SensorFrame& sensors) noexcept {
  using Ended = OpenLoopRecord::Ended;
  if (stopped_ || record_.ended != Ended::Time) return;  // fading out already
  constexpr double kFraction = 0.5;
  // Judged on what the offset added: a fight left over from before (the job lets the hold
  // settle first) must not end the offset before it began.
  const double fight_now = safety_.monitor().force_fight(table_);
  const double fight_limit = limits_.force_fight_pa.limit;
  // Never above three quarters of the trip: a fight left high ends the offset at once.
  const double end_at = std::min(
      std::max(kFraction * fight_limit, fight_start_ + 0.2 * fight_limit), 0.75 * fight_limit);
  const bool fight = fight_now >= end_at;
  const bool pressure =
      std::abs(sensors.pressure_pa[actuator]) >= kFraction * limits_.actuator_pressure_pa.limit;
  if (!fight && !pressure) return;
  record_.ended = fight ? Ended::ForceFight : Ended::LoadPressure;
  law_.fade_out();
}

void OpenLoopController::record(std::uint64_t tick, const hal::SensorFrame& sensors) noexcept {
  if (!active_) return;
  const auto a = static_cast<std::size_t>(record_.actuator);
  const double x = sensors.displacement_m[a];
  const double p = sensors.pressure_pa[a];
  if (record_.start_tick == tick) {
    record_.displacement_start_m = x;
    record_.pressure_start_pa = p;
    fight_start_ = safety_.monitor().force_fight(table_);
  }
  const ServoMode m = law_.mode();
  const bool ended_here = (m == ServoMode::Hold || m == ServoMode::Off) && !cut_;
  if (m == ServoMode::OpenLoop || ended_here) {
    // This tick's output was open loop still (the mode after it is entered at the end of its
    // last tick).
    record_.displacement_end_m = x;
    record_.pressure_end_pa = p;
    for (int t = 0; t < law_.tables(); ++t) {
      record_.max_internal_pressure_pa =
          std::max(record_.max_internal_pressure_pa, law_.telemetry(t).internal_pressure_pa);
    }
  }
  if (m == ServoMode::OpenLoop) {
    end_near_limits(a, sensors);
    return;
  }
  active_ = false;
  record_.end_tick = tick;
  if (safety_.latched()) {
    record_.outcome = OpenLoopRecord::Outcome::Faulted;
  } else if (cut_ || m == ServoMode::Abort) {
    record_.outcome = OpenLoopRecord::Outcome::Aborted;  // an abort's ramp, or hydraulics off
  } else {
    record_.outcome =
        stopped_ ? OpenLoopRecord::Outcome::Stopped : OpenLoopRecord::Outcome::Completed;
  }
}

}  // namespace shake::daemon
