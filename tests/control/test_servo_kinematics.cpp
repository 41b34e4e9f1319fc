// Table kinematics against the identities they must satisfy on the shipped geometry.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "config/load.hpp"
#include "control/servo/table_kinematics.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::servo::servo_kinematics_test {
namespace {

using shake::test::sim_rig;

TEST(TableKinematics, LeastSquaresInvertsTheJacobian) {
  const auto k = TableKinematics::from_config(sim_rig().tables[0]);
  ASSERT_EQ(k.actuators, 8);
  const Eigen::MatrixXd identity = k.lsq * k.jacobian;
  EXPECT_TRUE(identity.isApprox(Eigen::MatrixXd::Identity(6, 6), 1e-12)) << identity;
}

TEST(TableKinematics, InternalProjectorKillsEveryPlatformMotion) {
  const auto k = TableKinematics::from_config(sim_rig().tables[1]);
  const Eigen::MatrixXd nj = k.internal * k.jacobian;
  EXPECT_LT(nj.cwiseAbs().maxCoeff(), 1e-12);
  // Idempotent, symmetric, rank m - 6 = 2: the two force-fight modes of 8 actuators.
  const Eigen::MatrixXd n = k.internal;
  EXPECT_TRUE((n * n).isApprox(n, 1e-12));
  EXPECT_TRUE(n.isApprox(n.transpose(), 1e-12));
  EXPECT_NEAR(n.trace(), 2.0, 1e-12);
}

TEST(TableKinematics, MeasuresAKnownPose) {
  const auto k = TableKinematics::from_config(sim_rig().tables[0]);
  Vector6 pose;
  pose << 0.01, -0.02, 0.005, 0.001, -0.002, 0.003;
  const ActuatorVector lengths = k.jacobian * pose;
  const Vector6 measured = k.lsq * lengths;
  EXPECT_TRUE(measured.isApprox(pose, 1e-12));
  // A pure X translation moves only the two X actuators.
  Vector6 x = Vector6::Zero();
  x(0) = 0.01;
  const ActuatorVector lx = k.jacobian * x;
  EXPECT_NEAR(lx(4), 0.01, 1e-15);
  EXPECT_NEAR(lx(5), 0.01, 1e-15);
  EXPECT_NEAR(lx.head(4).norm() + lx.tail(2).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace shake::control::servo::servo_kinematics_test
