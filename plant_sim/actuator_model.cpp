#include "plant_sim/actuator_model.hpp"

#include <algorithm>
#include <cmath>

#include "plant_sim/orifice.hpp"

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

// A piston driven far into its cushion must not make a volume vanish: keep a tenth of the dead
// volume as the floor (the cushion force has long stopped it by then).
double ActuatorParams::chamber_volume_a(double xp) const {
  return std::max(dead_volume_m3 + area_m2 * (0.5 * stroke_m + xp), 0.1 * dead_volume_m3);
}

double ActuatorParams::chamber_volume_b(double xp) const {
  return std::max(dead_volume_m3 + area_m2 * (0.5 * stroke_m - xp), 0.1 * dead_volume_m3);
}

double ActuatorParams::hydraulic_stiffness(double xp) const {
  return bulk_modulus_pa * area_m2 * area_m2 *
         (1.0 / chamber_volume_a(xp) + 1.0 / chamber_volume_b(xp));
}

ActuatorRates actuator_derivative(const ActuatorParams& p, const ActuatorState& s,
                                  const ActuatorInputs& in) {
  ActuatorRates r;
  r.spool = valve_derivative(p.valve, s.spool, in.command, in.spool_stuck);

  const double opening = saturate_unit(s.spool.position);
  const ChamberFlows q = chamber_flows(p.valve.land_coeff, opening, in.supply_pa, in.tank_pa, s.pa,
                                       s.pb, p.valve.laminar_dp_pa);
  const double leak = p.leakage_m3ps_per_pa * (s.pa - s.pb);
  const double piston_flow = p.area_m2 * in.vp;
  r.pa = p.bulk_modulus_pa / p.chamber_volume_a(in.xp) * (q.into_a - piston_flow - leak);
  r.pb = p.bulk_modulus_pa / p.chamber_volume_b(in.xp) * (q.into_b + piston_flow + leak);

  const double vs = p.friction_smoothing_mps;
  const double friction =
      p.coulomb_n * in.vp / std::sqrt(in.vp * in.vp + vs * vs) + p.viscous_nspm * in.vp;
  double stop = 0;
  const double penetration = std::abs(in.xp) - 0.5 * p.stroke_m;
  if (penetration > 0) {
    stop = -std::copysign(p.stop_stiffness_npm * penetration, in.xp) - p.stop_damping_nspm * in.vp;
  }
  r.force_n = p.area_m2 * (s.pa - s.pb) - friction + stop;
  return r;
}

}  // namespace shake::plant
