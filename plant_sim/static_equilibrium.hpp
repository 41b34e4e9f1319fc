// The static rest state of the rig, from which every simulation starts.
//
// 1. Specimen on its bearings (platforms at rest): solve the 6x6 bearing stiffness
//        K_s = sum_b T_b^T diag(k_b) T_b,   T_b = [I, -[r_b]x]   (delta_b = T_b q_s)
//    for the sag K_s q_sag = -W_s under its weight W_s = [0, 0, -m_s g, 0, 0, 0]; each bearing
//    then carries F0_b = -diag(k_b) T_b q_sag. These become the bearing preloads, and the loaded
//    position is the specimen's zero (its spring lengths absorb the sag).
// 2. Each platform: its actuators must supply the generalised force w = -(W_p - sum_b [F0_b;
//    b x F0_b]) (its weight plus its share of the specimen). With 8 actuators for 6 DOF the
//    split is statically indeterminate; the rest state takes the minimum-norm split
//        F = J (J^T J)^-1 w
//    (the one a force-balance loop that removes the internal fight drives to), so the vertical
//    actuators carry the weight and the horizontal ones carry nothing on a symmetric rig.
// 3. Chamber pressures pA,B = p_m +- F / (2A) around the mean p_m = (Ps + Pt) / 2 of a
//    critically-centred valve at null, with the spool at null and every body at rest.
#pragma once

#include <Eigen/Core>

#include "plant_sim/rig_model.hpp"

namespace shake::plant {

/// Fills p.bearings[*].preload_n (step 1). Requires the bearings' geometry and stiffness.
void set_bearing_preloads(RigParams& p);

/// Static force of each actuator at rest (step 2), N, in actuator order.
Eigen::VectorXd rest_actuator_forces(const RigParams& p);

/// The rest state (step 3) with trapped mean chamber pressure `mean_chamber_pa` and the supply
/// state at `supply_pa`.
Eigen::VectorXd rest_state(const RigParams& p, double mean_chamber_pa, double supply_pa);

}  // namespace shake::plant
