// Sensor readings of a rig in motion, for the benchmarks that time the servo law and the safety
// monitor without a plant: every table 10 mm in x and y at 2 Hz from rest, the LVDTs,
// accelerometers and pressures agreeing with it (small, different wiggles on each), and the
// valve openings that give those velocities by the flow model of control/safety/flow_check.hpp,
// so that the monitor takes the path of every normal tick (no trip).
#pragma once

#include <cmath>
#include <vector>

#include "config/rig_config.hpp"
#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"

namespace shake::bench {

class MovingRigReadings {
 public:
  explicit MovingRigReadings(const config::RigConfig& rig)
      : rig_(rig),
        l_(static_cast<std::size_t>(rig.actuator_count())),
        p_(l_.size()),
        a_(l_.size()),
        applied_(l_.size()) {
    for (const auto& t : rig.tables) k_.push_back(control::servo::TableKinematics::from_config(t));
    kq_ = rig.actuator.valve.rated_flow_lpm / 60000.0 /
          std::sqrt(rig.actuator.valve.rated_pressure_drop_pa);
    readings_.displacement_m = l_;
    readings_.pressure_pa = p_;
    readings_.acceleration_g = a_;
    // The monitor reads `applied` (what the valves do), not the law's output: the law holds a
    // pose while the readings move, as no plant would let it.
    readings_.valve = applied_;
    readings_.supply_target_pa = rig.hydraulics.supply_pressure_pa;
  }

  /// The readings of `tick`.
  void read(int tick) {
    using namespace control::servo;
    const double t = tick / rig_.fs_hz, w = 2 * M_PI * 2.0;
    Vector6 q = Vector6::Zero(), v = q, acc = q;
    q(0) = q(1) = 0.01 * (1 - std::cos(w * t));
    v(0) = v(1) = 0.01 * w * std::sin(w * t);
    acc(0) = acc(1) = 0.01 * w * w * std::cos(w * t) / rig_.gravity_mps2;
    const double ps = rig_.hydraulics.supply_pressure_pa, area = rig_.actuator.area_m2;
    std::size_t i = 0;
    for (const TableKinematics& k : k_) {
      const ActuatorVector lt = k.jacobian * q, at = k.jacobian * acc, vt = k.jacobian * v;
      for (int j = 0; j < k.actuators; ++j, ++i) {
        const double wiggle = static_cast<double>(i);
        l_[i] = lt(j) + 1e-6 * std::sin(0.37 * tick + wiggle);
        a_[i] = at(j) + 1e-3 * std::sin(0.91 * tick + wiggle);
        p_[i] = 3e6 + 1e5 * std::sin(0.05 * tick + wiggle);
        applied_[i] = vt(j) * area / (kq_ * std::sqrt(ps - std::copysign(1.0, vt(j)) * p_[i]));
      }
    }
    readings_.supply_pa = ps + 1e4 * std::sin(0.13 * tick);
  }

  /// What the servo law reads.
  [[nodiscard]] control::servo::SensorView sensors() const { return {l_, p_, a_}; }
  /// What the monitor reads.
  [[nodiscard]] const control::safety::Readings& readings() const { return readings_; }

 private:
  const config::RigConfig& rig_;
  std::vector<control::servo::TableKinematics> k_;
  std::vector<double> l_, p_, a_, applied_;
  double kq_ = 0;
  control::safety::Readings readings_;
};

}  // namespace shake::bench
