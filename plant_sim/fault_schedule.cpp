#include "plant_sim/fault_schedule.hpp"

#include <algorithm>

namespace shake::plant {

FaultState::FaultState(int actuators)
    : sensors(static_cast<std::size_t>(actuators)),
      spool_stuck(static_cast<std::size_t>(actuators), 0) {}

FaultSchedule::FaultSchedule(std::vector<config::FaultEvent> events) : events_(std::move(events)) {
  std::stable_sort(events_.begin(), events_.end(),
                   [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
}

void FaultSchedule::apply_due(double t, FaultState& state) {
  const int n = static_cast<int>(state.spool_stuck.size());
  if (state.estop_active && t >= state.estop_release_s) state.estop_active = false;
  while (next_ < events_.size() && events_[next_].time_s <= t) {
    const config::FaultEvent& e = events_[next_++];
    const bool has_actuator = e.actuator_index >= 0 && e.actuator_index < n;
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
}

}  // namespace shake::plant
