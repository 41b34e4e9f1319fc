#include "control/safety/stroke_guard.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shake::control::safety {

StrokeGuard::StrokeGuard(const config::RigConfig& rig)
    : c_(rig.safety.stroke),
      omega_(2.0 * std::numbers::pi * rig.safety.stroke.oil_column_hz),
      creep_(rig.safety.rest_velocity_mps) {
  const double alpha = LowPass::pole(c_.velocity_filter_hz, rig.fs_hz);
  std::size_t i = 0;
  for (const auto& t : rig.tables) {
    for (const auto& a : t.actuators) {
      const double half = a.stroke_m / 2;
      line_[i] = half - c_.margin_m;
      hard_[i] = 0.5 * (half + line_[i]);
      velocity_[i].alpha = alpha;
      ++i;
    }
  }
}

void StrokeGuard::update(int i, double x, double v) noexcept {
  const auto k = static_cast<std::size_t>(i);
  const double vf = velocity_[k].step(v);
  const double out = std::max(0.0, x >= 0 ? vf : -vf);
  x_[k] = std::abs(x);
  v_out_[k] = out;
  stop_[k] = x_[k] + out * c_.reaction_s +
             std::max(out / omega_, out * out / (2.0 * c_.deceleration_mps2));
}

bool StrokeGuard::tripped(int i) const noexcept {
  const auto k = static_cast<std::size_t>(i);
  return (stop_[k] >= line_[k] && v_out_[k] > creep_) || x_[k] >= hard_[k];
}

}  // namespace shake::control::safety
