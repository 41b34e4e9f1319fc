#include <algorithm>
#include <cmath>

#include "config/rig_config.hpp"

namespace shake::config {

const char* trip_action_name(TripAction a) {
  switch (a) {
    case TripAction::Indicate:
      return "indicate";
    case TripAction::Stop:
      return "stop";
    case TripAction::Abort:
      return "abort";
    case TripAction::HydraulicsOff:
      return "hydraulics_off";
  }
  return "?";
}

namespace {

/// The braking deceleration every table can count on along every axis: the actuators along
/// an axis at full differential pressure (supply - return) against the platform and its share
/// of the specimen; vertically gravity takes its part of the upward force.
double braking_deceleration(const RigConfig& rig) {
  const double dp = rig.hydraulics.supply_pressure_pa - rig.hydraulics.return_pressure_pa;
  const double force_per_actuator = rig.actuator.area_m2 * dp;
  const double specimen_share = rig.specimen && !rig.tables.empty()
                                    ? rig.specimen->mass_kg / static_cast<double>(rig.tables.size())
                                    : 0.0;
  double lowest = 1e9;
  for (const auto& t : rig.tables) {
    const double mass = t.platform.mass_kg + specimen_share;
    for (int axis = 0; axis < 3; ++axis) {
      double along = 0;  // actuators' capacity projected on the axis
      for (const auto& a : t.actuators)
        along += std::abs(a.direction[static_cast<std::size_t>(axis)]);
      if (along < 1e-9) continue;
      double force = along * force_per_actuator;
      if (axis == 2) force -= mass * rig.gravity_mps2;
      lowest = std::min(lowest, force / mass);
    }
  }
  return lowest < 1e9 && lowest > 0 ? lowest : 1.0;
}

/// Velocity of an unloaded actuator with the valve wide open at the supply pressure.
double no_load_velocity(const RigConfig& rig) {
  const auto& v = rig.actuator.valve;
  const double dp = rig.hydraulics.supply_pressure_pa - rig.hydraulics.return_pressure_pa;
  const double flow =
      v.rated_flow_lpm / 60000.0 * std::sqrt(std::max(dp, 0.0) / v.rated_pressure_drop_pa);
  return flow / rig.actuator.area_m2;
}

}  // namespace

SafetyConfig derive_safety_defaults(const RigConfig& rig) {
  SafetyConfig s;
  const auto& lim = rig.limits;
  const double dp = rig.hydraulics.supply_pressure_pa - rig.hydraulics.return_pressure_pa;
  s.stroke.deceleration_mps2 = braking_deceleration(rig);
  const double v_drive = *std::max_element(lim.velocity_mps.begin(), lim.velocity_mps.end());
  s.actuator_velocity_mps.limit = std::min(1.25 * v_drive, 0.95 * no_load_velocity(rig));
  s.actuator_pressure_pa.limit = 0.9 * dp;
  s.force_fight_pa.limit = 0.32 * dp;
  for (std::size_t i = 0; i < 3; ++i) {
    s.dof_displacement_m.limit[i] = 1.1 * lim.displacement_m[i];
    s.dof_velocity_mps.limit[i] = 1.25 * lim.velocity_mps[i];
    s.dof_acceleration_g.limit[i] = 1.5 * lim.acceleration_g[i];
  }
  s.dof_rotation_rad.limit = 1.5 * lim.rotation_rad;
  return s;
}

}  // namespace shake::config
