// Per-channel tests of the raw readings: not finite, at the ADC's full scale, frozen, and an
// LVDT reading beyond what the end stops allow.
//
// Saturation: the ADC of +-range with n bits reads -range .. range - q (q = range / 2^(n-1),
// plant_sim/converter.hpp); a reading within half a step of either end is the transducer or
// its conditioner at its limit, not a measurement (a broken LVDT core reads full stroke
// forever). Frozen: a live transducer's noise moves its reading by at least an ADC step now
// and then (5 um of LVDT noise is 0.8 of a 6 um step; the pressure and acceleration channels
// see 20 and 13 steps), so `frozen_ticks` identical readings in a row mean a stuck or zeroed
// channel. At 0.8 steps of noise two successive readings agree with probability ~0.33, so 50
// in a row happen by chance with probability ~1e-24. A channel quieter than half a step must
// turn this test off (frozen_ticks: 0). RT-safe after construction.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "config/rig_config.hpp"

namespace shake::control::safety {

inline constexpr int kSensorKinds = 3;  ///< config::SensorKind: displacement, pressure, accel

class SensorChecks {
 public:
  explicit SensorChecks(const config::RigConfig& rig);

  /// One tick of every channel. \note RT-safe.
  void update(std::span<const double> displacement, std::span<const double> pressure,
              std::span<const double> acceleration) noexcept;

  [[nodiscard]] bool invalid(int kind, int i) const noexcept { return bit(invalid_, kind, i); }
  [[nodiscard]] bool saturated(int kind, int i) const noexcept { return bit(saturated_, kind, i); }
  [[nodiscard]] bool out_of_range(int i) const noexcept { return bit(range_, 0, i); }
  [[nodiscard]] bool frozen(int kind, int i) const noexcept { return bit(frozen_, kind, i); }
  /// Any of the tests fails for actuator i (any sensor): its readings are suspect.
  [[nodiscard]] bool suspect(int i) const noexcept;
  [[nodiscard]] double reading(int kind, int i) const noexcept {
    return last_[static_cast<std::size_t>(kind)][static_cast<std::size_t>(i)];
  }
  [[nodiscard]] double full_scale(int kind) const noexcept {
    return range_of_[static_cast<std::size_t>(kind)];
  }
  [[nodiscard]] double half_stroke(int i) const noexcept {
    return half_stroke_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] int frozen_ticks() const noexcept { return frozen_ticks_; }
  /// Ticks the reading has repeated itself (0: it changed in this tick).
  [[nodiscard]] int unchanged(int kind, int i) const noexcept {
    return same_[static_cast<std::size_t>(kind)][static_cast<std::size_t>(i)];
  }

 private:
  using Mask = std::array<std::uint32_t, kSensorKinds>;
  static bool bit(const Mask& m, int kind, int i) noexcept {
    return (m[static_cast<std::size_t>(kind)] >> static_cast<unsigned>(i)) & 1u;
  }
  void check(int kind, int i, double value) noexcept;

  int actuators_ = 0;
  int frozen_ticks_ = 0;
  double range_margin_ = 0;
  std::array<double, kSensorKinds> range_of_{};
  std::array<double, kSensorKinds> step_of_{};
  std::array<double, config::kMaxRigActuators> half_stroke_{};
  std::array<std::array<double, config::kMaxRigActuators>, kSensorKinds> last_{};
  std::array<std::array<int, config::kMaxRigActuators>, kSensorKinds> same_{};
  Mask invalid_{}, saturated_{}, range_{}, frozen_{};
};

}  // namespace shake::control::safety
