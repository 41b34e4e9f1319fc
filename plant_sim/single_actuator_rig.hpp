// One actuator driving a rigid mass along its axis: the smallest system that shows the
// oil-column resonance, for tests and tuning.
//
//     m x'' = F(actuator_model.hpp, xp = x, vp = x')          (no gravity: a horizontal axis)
// State [xv, xv', pA, pB, x, x']. Linearised at mid-stroke with the valve at null, the mass
// rides on the oil spring k_h = 2 beta A^2 / V, so valve command -> acceleration resonates at
//     f_h = sqrt(k_h / m) / (2 pi)
// and a saturated valve at no load drives it at v0 = Kq sqrt(Ps - PL) / A, PL = friction / A.
#pragma once

#include <Eigen/Core>

#include "plant_sim/actuator_model.hpp"
#include "plant_sim/rk4.hpp"

namespace shake::plant {

struct SingleActuatorParams {
  ActuatorParams actuator;
  double mass_kg = 1000.0;
  double supply_pa = 25e6;
  double tank_pa = 0.0;
};

using SingleActuatorState = Eigen::Matrix<double, 6, 1>;

/// Pure derivative of the single-actuator system for a held valve command.
SingleActuatorState single_actuator_derivative(const SingleActuatorParams& p,
                                               const SingleActuatorState& x, double command);

/// At rest at position x0, spool at null, both chambers at (Ps + Pt) / 2.
SingleActuatorState single_actuator_rest(const SingleActuatorParams& p, double x0 = 0.0);

/// Integrates `duration_s` with step h, command held.
void single_actuator_advance(const SingleActuatorParams& p, SingleActuatorState& x, double command,
                             double duration_s, double h, Rk4Workspace<SingleActuatorState>& w);

}  // namespace shake::plant
