#include "control/safety/sensor_checks.hpp"

#include <cmath>

namespace shake::control::safety {

SensorChecks::SensorChecks(const config::RigConfig& rig)
    : actuators_(rig.actuator_count()),
      frozen_ticks_(rig.safety.plausibility.frozen_ticks),
      range_margin_(rig.safety.plausibility.displacement_range_m) {
  const config::SensorChannelConfig* ch[kSensorKinds] = {
      &rig.sensors.displacement, &rig.sensors.pressure, &rig.sensors.acceleration};
  for (std::size_t k = 0; k < kSensorKinds; ++k) {
    range_of_[k] = ch[k]->range;
    step_of_[k] = ch[k]->range / std::ldexp(1.0, ch[k]->bits - 1);
  }
  int i = 0;
  for (const auto& t : rig.tables)
    for (const auto& a : t.actuators) half_stroke_[static_cast<std::size_t>(i++)] = a.stroke_m / 2;
}

void SensorChecks::check(int kind, int i, double value) noexcept {
  const auto k = static_cast<std::size_t>(kind);
  const auto n = static_cast<std::size_t>(i);
  const std::uint32_t b = 1u << static_cast<unsigned>(i);
  const bool finite = std::isfinite(value);
  if (!finite) invalid_[k] |= b;
  const double top = range_of_[k] - 1.5 * step_of_[k];  // the top code is range - one step
  if (finite && (value >= top || value <= -range_of_[k] + 0.5 * step_of_[k])) saturated_[k] |= b;
  if (kind == 0 && finite && std::abs(value) > half_stroke_[n] + range_margin_) range_[0] |= b;
  int& same = same_[k][n];
  same = value == last_[k][n] ? same + 1 : 0;  // NaN never equals: the NaN test has it
  last_[k][n] = value;
  if (frozen_ticks_ > 0 && same + 1 >= frozen_ticks_) frozen_[k] |= b;
}

void SensorChecks::update(std::span<const double> displacement, std::span<const double> pressure,
                          std::span<const double> acceleration) noexcept {
  invalid_ = saturated_ = range_ = frozen_ = Mask{};
  for (int i = 0; i < actuators_; ++i) {
    const auto n = static_cast<std::size_t>(i);
    check(0, i, displacement[n]);
    check(1, i, pressure[n]);
    check(2, i, acceleration[n]);
  }
}

bool SensorChecks::suspect(int i) const noexcept {
  for (int k = 0; k < kSensorKinds; ++k) {
    if (invalid(k, i) || saturated(k, i) || frozen(k, i)) return true;
  }
  return out_of_range(i);
}

}  // namespace shake::control::safety
