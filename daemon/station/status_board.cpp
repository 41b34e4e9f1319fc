#include "daemon/station/status_board.hpp"

namespace shake::daemon {

StatusBoard::StatusBoard() noexcept {
  record_.store(FaultRecord{});
  warning_.store(FaultRecord{});
  open_loop_.store(OpenLoopRecord{});
}

void StatusBoard::publish(const StationStatus& s) noexcept {
  tick_.store(s.tick, std::memory_order_relaxed);
  time_.store(s.time_s, std::memory_order_relaxed);
  mode_.store(static_cast<std::uint8_t>(s.servo_mode), std::memory_order_relaxed);
  fault_.store(static_cast<std::uint8_t>(s.fault), std::memory_order_relaxed);
  fault_actuator_.store(s.fault_actuator, std::memory_order_relaxed);
  supply_.store(s.supply_pressure_pa, std::memory_order_relaxed);
  run_id_.store(s.run_id, std::memory_order_relaxed);
  run_index_.store(s.run_index, std::memory_order_relaxed);
  record_.store(s.fault_record);
  warning_.store(s.last_warning);
  warnings_.store(s.warnings, std::memory_order_relaxed);
  margins_.store(s.margins);
  open_loop_.store(s.open_loop);
  supply_stage_.store(static_cast<std::uint8_t>(s.supply_stage), std::memory_order_relaxed);
  // Last, with release: a reader that loads it first (acquire) sees the rest of this tick's.
  internal_.store(s.max_internal_pressure_pa, std::memory_order_release);
}

StationStatus StatusBoard::load() const noexcept {
  StationStatus s;
  s.max_internal_pressure_pa = internal_.load(std::memory_order_acquire);
  s.tick = tick_.load(std::memory_order_relaxed);
  s.time_s = time_.load(std::memory_order_relaxed);
  s.servo_mode = static_cast<control::servo::ServoMode>(mode_.load(std::memory_order_relaxed));
  s.fault = static_cast<FaultCode>(fault_.load(std::memory_order_relaxed));
  s.fault_actuator = fault_actuator_.load(std::memory_order_relaxed);
  s.supply_pressure_pa = supply_.load(std::memory_order_relaxed);
  s.run_id = run_id_.load(std::memory_order_relaxed);
  s.run_index = run_index_.load(std::memory_order_relaxed);
  s.fault_record = record_.load();
  s.last_warning = warning_.load();
  s.warnings = warnings_.load(std::memory_order_relaxed);
  s.margins = margins_.load();
  s.open_loop = open_loop_.load();
  s.supply_stage = static_cast<SupplyStage>(supply_stage_.load(std::memory_order_relaxed));
  return s;
}

}  // namespace shake::daemon
