// One double-rod hydraulic actuator with its servo valve: parameters, state, pure derivative.
//
// Piston position xp (elongation from mid-stroke) and velocity vp come from the body it drives.
// Chamber volumes from the stroke s and the dead (hose + valve block) volume V0:
//     VA = V0 + A (s/2 + xp),   VB = V0 + A (s/2 - xp)
// Pressure build-up with effective bulk modulus beta, cross-piston leakage Cl:
//     pA' = beta / VA (QA - A vp - Cl (pA - pB))
//     pB' = beta / VB (QB + A vp + Cl (pA - pB))
// with QA, QB the valve flows (orifice.hpp) and the spool per valve_model.hpp. Force on the
// body along the line of action:
//     F = A (pA - pB) - Fc vp / sqrt(vp^2 + vs^2) - cv vp + F_stop
// Coulomb friction Fc is smoothed over vs (an algebraic sigmoid: as smooth as tanh near zero,
// much cheaper); cv is viscous friction. Past +-s/2 the piston meets an end-stop cushion:
//     F_stop = -sign(xp) k_stop (|xp| - s/2) - c_stop vp     while |xp| > s/2.
// Linearised at mid-stroke the oil column is a spring k_h = beta A^2 (1/VA + 1/VB) = 2 beta A^2/V.
// Pressures are not clipped at zero: cavitation is outside this model (the servo loop keeps the
// chambers well pressurised; the fault tests only lower the supply).
#pragma once

#include <algorithm>
#include <cmath>
#include "config/rig_config.hpp"

#include "plant_sim/orifice.hpp"
#include "plant_sim/valve_model.hpp"

namespace shake::plant {

struct ActuatorParams {
  double area_m2 = 0;
  double stroke_m = 0;
  double dead_volume_m3 = 0;
  double bulk_modulus_pa = 0;
  double leakage_m3ps_per_pa = 0;
  double coulomb_n = 0;
  double viscous_nspm = 0;
  double friction_smoothing_mps = 1e-3;
  double stop_stiffness_npm = 0;
  double stop_damping_nspm = 0;
  ValveParams valve;

  static ActuatorParams from_config(const config::RigConfig& rig, double stroke_m);
  /// Oil-column stiffness at piston position xp: beta A^2 (1/VA + 1/VB), N/m.
  [[nodiscard]] double hydraulic_stiffness(double xp = 0.0) const;
  // A piston driven far into its cushion must not make a volume vanish: a tenth of the dead
  // volume is the floor (the cushion force has long stopped it by then).
  [[nodiscard]] double chamber_volume_a(double xp) const {
    return std::max(dead_volume_m3 + area_m2 * (0.5 * stroke_m + xp), 0.1 * dead_volume_m3);
  }
  [[nodiscard]] double chamber_volume_b(double xp) const {
    return std::max(dead_volume_m3 + area_m2 * (0.5 * stroke_m - xp), 0.1 * dead_volume_m3);
  }
};

struct ActuatorState {
  ValveState spool;
  double pa = 0;  ///< chamber A (extends the rod), Pa
  double pb = 0;  ///< chamber B, Pa
};

struct ActuatorRates {
  ValveRates spool;
  double pa = 0;
  double pb = 0;
  double force_n = 0;  ///< on the driven body, along the line of action
};

/// Everything outside the actuator that its derivative depends on.
struct ActuatorInputs {
  double xp = 0;         ///< piston position from mid-stroke, m
  double vp = 0;         ///< piston velocity, m/s
  double command = 0;    ///< valve command, -1..1
  double supply_pa = 0;  ///< Ps
  double tank_pa = 0;    ///< Pt
  bool spool_stuck = false;
};

// Inline: it runs 16 times per derivative evaluation, 4 evaluations per RK4 step.
inline ActuatorRates actuator_derivative(const ActuatorParams& p, const ActuatorState& s,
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
