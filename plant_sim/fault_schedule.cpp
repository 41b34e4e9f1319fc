#include "plant_sim/fault_schedule.hpp"

#include <algorithm>
#include <limits>

namespace shake::plant {

FaultState::FaultState(int actuators)
    : sensors(static_cast<std::size_t>(actuators)),
      spool_stuck(static_cast<std::size_t>(actuators), 0) {}

FaultSchedule::FaultSchedule(std::vector<config::FaultEvent> events) {
  for (auto& e : events) {
    const bool lasts = e.duration_s > 0 && e.kind != config::FaultKind::IoHang &&
                       e.kind != config::FaultKind::EStop;
    steps_.push_back({e, false});
    if (lasts) {
      config::FaultEvent end = e;
      end.time_s = e.time_s + e.duration_s;
      steps_.push_back({end, true});
    }
  }
  std::stable_sort(steps_.begin(), steps_.end(),
                   [](const auto& a, const auto& b) { return a.event.time_s < b.event.time_s; });
}

namespace {

void begin(const config::FaultEvent& e, bool has_actuator, FaultState& state) {
  switch (e.kind) {
    case config::FaultKind::SensorDropout:
      if (has_actuator) {
        SensorFault& f = state.sensor(e.actuator_index, e.sensor);
        f.dropout = true;
        f.mode = e.mode;
      }
      break;
    case config::FaultKind::SensorBias:
      if (has_actuator) state.sensor(e.actuator_index, e.sensor).bias += e.bias;
      break;
    case config::FaultKind::ValveStuck:
      if (has_actuator) state.spool_stuck[static_cast<std::size_t>(e.actuator_index)] = 1;
      break;
    case config::FaultKind::SupplyLoss:
      state.supply_ceiling_pa = std::min(state.supply_ceiling_pa, e.pressure_pa);
      break;
    case config::FaultKind::IoHang:
      state.io_hang_s += e.duration_s;
      break;
    case config::FaultKind::EStop:
      state.estop_active = true;
      if (e.duration_s > 0) state.estop_release_s = e.time_s + e.duration_s;
      break;
    case config::FaultKind::PressureSwitch:
      state.supply_ok = false;
      break;
  }
}

void end(const config::FaultEvent& e, bool has_actuator, FaultState& state) {
  switch (e.kind) {
    case config::FaultKind::SensorDropout:
      if (has_actuator) state.sensor(e.actuator_index, e.sensor).dropout = false;
      break;
    case config::FaultKind::SensorBias:
      if (has_actuator) state.sensor(e.actuator_index, e.sensor).bias -= e.bias;
      break;
    case config::FaultKind::ValveStuck:
      if (has_actuator) state.spool_stuck[static_cast<std::size_t>(e.actuator_index)] = 0;
      break;
    case config::FaultKind::SupplyLoss:
      state.supply_ceiling_pa = std::numeric_limits<double>::infinity();
      break;
    case config::FaultKind::PressureSwitch:
      state.supply_ok = true;
      break;
    case config::FaultKind::IoHang:
    case config::FaultKind::EStop:
      break;  // never scheduled: a hang ends by itself, an e-stop by estop_release_s
  }
}

}  // namespace

void FaultSchedule::apply_due(double t, FaultState& state) {
  const int n = static_cast<int>(state.spool_stuck.size());
  if (state.estop_active && t >= state.estop_release_s) state.estop_active = false;
  while (next_ < steps_.size() && steps_[next_].event.time_s <= t) {
    const Step& step = steps_[next_++];
    const config::FaultEvent& e = step.event;
    const bool has_actuator = e.actuator_index >= 0 && e.actuator_index < n;
    (step.ends ? end : begin)(e, has_actuator, state);
  }
}

}  // namespace shake::plant
