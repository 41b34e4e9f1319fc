// The drive buffer maps channels onto table DOFs and differentiates without lag.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/load.hpp"
#include "control/servo/drive_buffer.hpp"

namespace shake::control::servo::servo_drive_buffer_test {
namespace {

TEST(DriveBuffer, MapsChannelsAndDifferentiatesASine) {
  const auto rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  const double fs = rig.fs_hz, f = 2.0, amp = 0.01, w = 2 * std::numbers::pi * f;
  const Eigen::Index n = 2000;
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(n, 6);
  for (Eigen::Index i = 0; i < n; ++i)
    drive(i, 3) = amp * std::sin(w * static_cast<double>(i) / fs);
  const DriveBuffer buffer(drive, rig.channels, 2, fs);  // column 3 is X2: table 1, x
  RigCommand cmd{};
  const Eigen::Index i = 777;
  buffer.command_at(i, cmd);
  const double t = static_cast<double>(i) / fs;
  EXPECT_NEAR(cmd[1].q(0), amp * std::sin(w * t), 1e-15);
  EXPECT_NEAR(cmd[1].v(0), amp * w * std::cos(w * t), 2e-4 * amp * w);
  EXPECT_NEAR(cmd[1].a(0), -amp * w * w * std::sin(w * t), 2e-4 * amp * w * w);
  EXPECT_EQ(cmd[0].q.norm(), 0.0);
  EXPECT_EQ(cmd[1].q.tail<5>().norm(), 0.0);
  buffer.command_at(n + 10, cmd);  // past the end: last pose, at rest
  EXPECT_DOUBLE_EQ(cmd[1].q(0), drive(n - 1, 3));
  EXPECT_EQ(cmd[1].v.norm(), 0.0);
}

TEST(DriveBuffer, RejectsAChannelCountMismatch) {
  const auto rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  EXPECT_THROW(DriveBuffer(Eigen::MatrixXd::Zero(10, 5), rig.channels, 2, rig.fs_hz),
               std::invalid_argument);
}

}  // namespace
}  // namespace shake::control::servo::servo_drive_buffer_test
