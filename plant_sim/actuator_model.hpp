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

#include "config/rig_config.hpp"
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
  [[nodiscard]] double chamber_volume_a(double xp) const;
  [[nodiscard]] double chamber_volume_b(double xp) const;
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

ActuatorRates actuator_derivative(const ActuatorParams& p, const ActuatorState& s,
                                  const ActuatorInputs& in);

}  // namespace shake::plant
