// Quantities of the rig's hydraulics that several layers derive from its configuration: the
// valve's flow gain and no-load velocity, and a chamber's oil volume with the piston centred.
#pragma once

#include <cmath>

#include "config/rig_config.hpp"

namespace shake::config {

/// Kq of the turbulent orifice law q = Kq x sqrt(dp): rated flow at the rated pressure drop.
inline double valve_flow_gain(const ValveConfig& v) {
  return v.rated_flow_lpm / 60000.0 / std::sqrt(v.rated_pressure_drop_pa);
}

/// The piston's velocity with the valve fully open and no load: Kq sqrt(Ps) / A.
inline double no_load_velocity_mps(const RigConfig& rig) {
  return valve_flow_gain(rig.actuator.valve) * std::sqrt(rig.hydraulics.supply_pressure_pa) /
         rig.actuator.area_m2;
}

/// One chamber's oil with the piston at mid-stroke: the dead volume and half the swept one.
inline double mid_stroke_chamber_m3(const ActuatorModelConfig& a, double stroke_m) {
  return a.hose_volume_m3 + a.area_m2 * 0.5 * stroke_m;
}

}  // namespace shake::config
