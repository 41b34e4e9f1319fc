#include "daemon/station/safety_supervisor.hpp"

#include <algorithm>

namespace shake::daemon {

using config::TripAction;
using control::safety::Trip;

namespace {
/// How strong an action is: a latched fault escalates only to a stronger one.
int action_strength(TripAction a) {
  return static_cast<int>(a);  // Indicate < Stop < Abort < HydraulicsOff
}
}  // namespace

SafetySupervisor::SafetySupervisor(const config::RigConfig& rig) : monitor_(rig) {}

std::optional<TripAction> SafetySupervisor::check(const control::safety::Readings& readings,
                                                  const control::servo::ServoController& law,
                                                  std::uint64_t tick, double time_s) noexcept {
  monitor_.update(readings, law);
  std::optional<TripAction> action;
  if (const Trip* t = monitor_.trip()) action = latch(*t, tick, time_s);
  if (const Trip* w = monitor_.warning()) {
    warn(*w, tick, time_s);
  } else {
    warned_last_tick_ = false;
  }
  return action;
}

std::optional<TripAction> SafetySupervisor::latch(FaultCode code, int actuator, std::uint64_t tick,
                                                  double time_s) noexcept {
  Trip t;
  t.code = code;
  // An I/O failure leaves the loop blind or its outputs unknown: valves null and the supply
  // cut at once, decided here and nowhere else (the backend only reports it).
  t.action = code == FaultCode::Io ? TripAction::HydraulicsOff : TripAction::Abort;
  t.actuator = static_cast<std::int16_t>(actuator);
  if (actuator >= 0) t.candidates = 1u << static_cast<unsigned>(actuator);
  return latch(t, tick, time_s);
}

std::optional<TripAction> SafetySupervisor::latch(const Trip& trip, std::uint64_t tick,
                                                  double time_s) noexcept {
  if (latched()) {
    // Latched already: only a stronger action is taken (a stop that a sensor fault or the
    // e-stop overtakes); the record keeps the first cause.
    if (action_strength(trip.action) <= action_strength(record_.trip.action)) return {};
    record_.escalated_by = trip.code;
    // The escalation is reported with its own evidence (the log, a fault event), once.
    FaultRecord escalation;
    escalation.trip = trip;
    escalation.tick = tick;
    escalation.time_s = time_s;
    escalation.escalates = record_.trip.code;
    events_.push(escalation);
  } else {
    // A sensor blamed stays blamed until reset: a reading that comes back (or lies on) is not
    // then evidence against its valve (an LVDT back from full scale looks like a valve flow).
    if (control::safety::is_sensor_fault(trip.code)) monitor_.blame(trip.candidates);
    record_ = FaultRecord{};
    record_.trip = trip;
    record_.tick = tick;
    record_.time_s = time_s;
    events_.push(record_);
  }
  record_.trip.action = trip.action;
  return trip.action;
}

void SafetySupervisor::warn(const Trip& trip, std::uint64_t tick, double time_s) noexcept {
  const bool same = warned_last_tick_ && trip.code == warning_.trip.code &&
                    trip.actuator == warning_.trip.actuator && trip.table == warning_.trip.table &&
                    trip.dof == warning_.trip.dof;
  warned_last_tick_ = true;
  if (same) return;  // the same crossing goes on: one warning for it
  warning_ = FaultRecord{};
  warning_.trip = trip;
  warning_.tick = tick;
  warning_.time_s = time_s;
  ++warnings_;
  events_.push(warning_);
}

void SafetySupervisor::reset(const StationCauses& now) noexcept {
  if (!latched() || cause_present(now)) return;
  record_ = FaultRecord{};
  monitor_.clear_blame();
}

void SafetySupervisor::track(std::span<const double> valve, std::uint64_t tick,
                             const StationCauses& now) noexcept {
  if (!latched()) return;
  const auto t = static_cast<std::int64_t>(tick);
  if (record_.null_tick < 0 &&
      std::all_of(valve.begin(), valve.end(), [](double u) { return u == 0.0; })) {
    record_.null_tick = t;
  }
  if (record_.rest_tick < 0 && monitor_.at_rest()) {
    // at_rest() has held for kRestTicks: the rest began that many ticks ago, after the latch.
    const auto since = static_cast<std::int64_t>(control::safety::SafetyMonitor::kRestTicks - 1);
    record_.rest_tick = std::max(static_cast<std::int64_t>(record_.tick), t - since);
  }
  record_.cause_present = cause_present(now);
}

bool SafetySupervisor::cause_present(const StationCauses& now) const noexcept {
  switch (record_.trip.code) {
    case FaultCode::None:
      return false;
    case FaultCode::Io:
      return now.io_failed;
    case FaultCode::Deadline:
      return now.loop_faulted;
    case FaultCode::ControlInvalid:  // a law at null cannot be tested: gone with the valves
      return false;
    default:  // the monitor's tests, as of the last tick
      return monitor_.cause_present(record_.trip);
  }
}

}  // namespace shake::daemon
