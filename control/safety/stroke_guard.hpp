// The end-of-stroke trip, from where each actuator would stop if its valve were nulled now.
//
// With x the LVDT (from mid-stroke), v its velocity (the actuator's own, kinematic_observer.hpp,
// low-passed at velocity_filter_hz) and v_out = max(0, v sign(x)) the speed toward the
// nearer end, the stopping point is (config/safety_config.hpp)
//     x_stop = |x| + v_out reaction_s + max(v_out / w, v_out^2 / (2 deceleration_mps2))
// and the guard trips when x_stop reaches the line L = half stroke - margin_m while the
// actuator moves outward (v_out above the rest velocity), or when |x| itself is past
// (half stroke + L) / 2, halfway from the line to the end stop, whatever its speed. So a
// table brought to rest near its end (by this trip) can be armed there and driven back
// inward, while a drive toward the end trips in time to stop inside the stroke. RT-safe.
#pragma once

#include <array>

#include "config/rig_config.hpp"
#include "control/safety/filters.hpp"

namespace shake::control::safety {

class StrokeGuard {
 public:
  explicit StrokeGuard(const config::RigConfig& rig);
  /// One tick of actuator i: LVDT x and velocity v. \note RT-safe.
  void update(int i, double x, double v) noexcept;
  /// The stroke trip condition of actuator i (as of its last update).
  [[nodiscard]] bool tripped(int i) const noexcept;
  [[nodiscard]] double stop_position(int i) const noexcept {
    return stop_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] double line(int i) const noexcept { return line_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double velocity(int i) const noexcept {
    return velocity_[static_cast<std::size_t>(i)].y;
  }

 private:
  config::StrokeGuardConfig c_;
  double omega_ = 1;
  double creep_ = 0;
  std::array<double, config::kMaxRigActuators> line_{};
  std::array<double, config::kMaxRigActuators> hard_{};
  std::array<double, config::kMaxRigActuators> x_{};
  std::array<double, config::kMaxRigActuators> stop_{};
  std::array<double, config::kMaxRigActuators> v_out_{};
  std::array<LowPass, config::kMaxRigActuators> velocity_{};
};

}  // namespace shake::control::safety
