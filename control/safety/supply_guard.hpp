// The supply pressure against the stage asked of it.
//
// The pump's target is known on the servo thread (hal::Backend::supply_pressure_target). The
// pressure the rig should have follows it: at once when the target falls, at half the
// configured ramp rate (hydraulics.supply_pressure_pa / pressure_ramp_s) when it rises, so a
// pump twice as slow as configured still passes. Under servo control the supply is lost when
// the measured pressure is below min_fraction of that (or unreadable). The stage published to
// status is measured, not asked: high from min_fraction of the supply pressure up, low from
// min_fraction of the low-pressure stage up, off below. RT-safe.
#pragma once

#include <cstdint>

#include "config/rig_config.hpp"

namespace shake::control::safety {

enum class SupplyStage : std::uint8_t { Off, Low, High };
const char* supply_stage_name(SupplyStage s);

class SupplyGuard {
 public:
  explicit SupplyGuard(const config::RigConfig& rig);
  /// One tick. \note RT-safe.
  void update(double measured_pa, double target_pa) noexcept;
  /// Below min_fraction of the pressure the rig should have now (or NaN).
  [[nodiscard]] bool low() const noexcept { return low_; }
  [[nodiscard]] double measured() const noexcept { return measured_; }
  [[nodiscard]] double threshold() const noexcept { return fraction_ * expected_; }
  /// Fall below the expected pressure over the fall allowed (1 trips; 0 with no stage asked).
  [[nodiscard]] double drop_used() const noexcept {
    if (!(expected_ > 0)) return 0.0;
    return (expected_ - measured_) / ((1.0 - fraction_) * expected_);
  }
  [[nodiscard]] SupplyStage stage() const noexcept { return stage_; }

 private:
  double fraction_ = 0.85;
  double rise_per_tick_ = 0;
  double high_pa_ = 0;
  double low_pa_ = 0;
  double expected_ = 0;
  double measured_ = 0;
  bool low_ = false;
  SupplyStage stage_ = SupplyStage::Off;
};

}  // namespace shake::control::safety
