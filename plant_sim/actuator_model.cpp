#include "plant_sim/actuator_model.hpp"

#include <algorithm>
#include <cmath>

namespace shake::plant {

ActuatorParams ActuatorParams::from_config(const config::RigConfig& rig, double stroke_m) {
  const auto& a = rig.actuator;
  ActuatorParams p;
  p.area_m2 = a.area_m2;
  p.stroke_m = stroke_m;
  p.dead_volume_m3 = a.hose_volume_m3;
  p.bulk_modulus_pa = rig.hydraulics.bulk_modulus_pa;
  p.leakage_m3ps_per_pa = a.leakage_m3ps_per_pa;
  p.coulomb_n = a.coulomb_friction_n;
  p.viscous_nspm = a.viscous_friction_nspm;
  p.friction_smoothing_mps = a.friction_smoothing_mps;
  p.stop_stiffness_npm = a.end_stop_stiffness_npm;
  p.stop_damping_nspm = a.end_stop_damping_nspm;
  p.valve = ValveParams::from_config(a.valve);
  return p;
}

double ActuatorParams::hydraulic_stiffness(double xp) const {
  return bulk_modulus_pa * area_m2 * area_m2 *
         (1.0 / chamber_volume_a(xp) + 1.0 / chamber_volume_b(xp));
}

}  // namespace shake::plant
