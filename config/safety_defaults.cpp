#include <algorithm>
#include <cmath>
#include <numbers>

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

/// The lowest oil-column frequency of any table along any axis: the actuators' trapped oil
/// at mid-stroke, k = beta A^2 (1/VA + 1/VB) each, against the platform and its specimen share.
double oil_column_hz(const RigConfig& rig) {
  const auto& a = rig.actuator;
  double stroke = 0;
  for (const auto& t : rig.tables)
    for (const auto& act : t.actuators) stroke = std::max(stroke, act.stroke_m);
  const double chamber = a.hose_volume_m3 + a.area_m2 * stroke / 2;  // the softest: longest
  const double k = 2.0 * rig.hydraulics.bulk_modulus_pa * a.area_m2 * a.area_m2 / chamber;
  const double specimen_share = rig.specimen && !rig.tables.empty()
                                    ? rig.specimen->mass_kg / static_cast<double>(rig.tables.size())
                                    : 0.0;
  double lowest = 1e9;
  for (const auto& t : rig.tables) {
    const double mass = t.platform.mass_kg + specimen_share;
    for (int axis = 0; axis < 3; ++axis) {
      double along = 0;  // actuators along the axis, as stiffness: sum of d_axis^2
      for (const auto& act : t.actuators) {
        const double d = act.direction[static_cast<std::size_t>(axis)];
        along += d * d;
      }
      if (along < 1e-9) continue;
      lowest = std::min(lowest, std::sqrt(along * k / mass) / (2.0 * std::numbers::pi));
    }
  }
  return lowest < 1e9 ? lowest : 1.0;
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
  s.stroke.oil_column_hz = oil_column_hz(rig);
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
