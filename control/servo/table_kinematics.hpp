// Kinematics of one platform on its actuators (small rotations, fixed lines of action).
//
// Actuator i acts along the unit vector d_i at the point p_i (platform frame, from the COM).
// For a small platform motion q = [t; theta] its elongation is
//     l_i = d_i . (t + theta x p_i) = [d_i^T, (p_i x d_i)^T] q,   i.e.  l = J q   (J: m x 6).
// With m > 6 actuators the platform is over-determined:
//     q = P l,  P = (J^T J)^-1 J^T                      (least squares from the m LVDTs)
// and actuator forces f have a part that moves nothing, the internal "force fight":
//     f_internal = N f,  N = I - J P                  (projector onto null(J^T))
// The same P maps the accelerometers (along the actuators, at p_i) to DOF accelerations.
#pragma once

#include <Eigen/Core>

#include "config/rig_config.hpp"

namespace shake::control::servo {

inline constexpr int kMaxTableActuators = config::kMaxTableActuators;
inline constexpr int kMaxTables = config::kMaxRigTables;

using Vector6 = Eigen::Matrix<double, 6, 1>;
/// Per-actuator vectors and matrices of one table: dynamic rows, fixed capacity (no heap).
using ActuatorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTableActuators, 1>;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxTableActuators, 6>;
using PseudoInverse = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxTableActuators>;
using NullProjector = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTableActuators,
                                    kMaxTableActuators>;

struct TableKinematics {
  Jacobian jacobian;       ///< J, m x 6
  PseudoInverse lsq;       ///< P = (J^T J)^-1 J^T, 6 x m
  NullProjector internal;  ///< N = I - J P, m x m (rank m - 6)
  int actuators = 0;

  /// Built off the RT path from the table's geometry (validated: rank 6, <= 16 actuators).
  static TableKinematics from_config(const config::TableConfig& table);
};

}  // namespace shake::control::servo
