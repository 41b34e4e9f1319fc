#include "control/servo/table_kinematics.hpp"

#include <Eigen/Dense>

namespace shake::control::servo {

TableKinematics TableKinematics::from_config(const config::TableConfig& table) {
  TableKinematics k;
  k.actuators = static_cast<int>(table.actuators.size());
  Eigen::MatrixXd j(k.actuators, 6);
  for (int i = 0; i < k.actuators; ++i) {
    const auto& a = table.actuators[static_cast<std::size_t>(i)];
    const Eigen::Vector3d d(a.direction[0], a.direction[1], a.direction[2]);
    const Eigen::Vector3d p(a.position_m[0], a.position_m[1], a.position_m[2]);
    j.row(i) << d.transpose(), p.cross(d).transpose();
  }
  const Eigen::MatrixXd lsq = (j.transpose() * j).ldlt().solve(j.transpose());
  k.jacobian = j;
  k.lsq = lsq;
  k.internal = Eigen::MatrixXd::Identity(k.actuators, k.actuators) - j * lsq;
  return k;
}

}  // namespace shake::control::servo
