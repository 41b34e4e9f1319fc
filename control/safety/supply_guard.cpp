#include "control/safety/supply_guard.hpp"

#include <algorithm>

namespace shake::control::safety {

const char* supply_stage_name(SupplyStage s) {
  switch (s) {
    case SupplyStage::Off:
      return "off";
    case SupplyStage::Low:
      return "low";
    case SupplyStage::High:
      return "high";
  }
  return "?";
}

SupplyGuard::SupplyGuard(const config::RigConfig& rig)
    : fraction_(rig.safety.supply.min_fraction),
      rise_per_tick_(0.5 * rig.hydraulics.supply_pressure_pa / rig.hydraulics.pressure_ramp_s /
                     rig.fs_hz),
      high_pa_(rig.hydraulics.supply_pressure_pa),
      low_pa_(rig.hydraulics.low_pressure_pa) {}

void SupplyGuard::update(double measured_pa, double target_pa) noexcept {
  expected_ = target_pa <= expected_ ? target_pa : std::min(target_pa, expected_ + rise_per_tick_);
  measured_ = measured_pa;
  // Written so that an unreadable (NaN) supply counts as lost, not as fine.
  low_ = expected_ > 0 && !(measured_pa >= fraction_ * expected_);
  if (measured_pa >= fraction_ * high_pa_) {
    stage_ = SupplyStage::High;
  } else if (measured_pa >= fraction_ * low_pa_) {
    stage_ = SupplyStage::Low;
  } else {
    stage_ = SupplyStage::Off;
  }
}

}  // namespace shake::control::safety
