// A drive ready to play: per sample, the DOF command of every table with its derivatives.
//
// Built off the RT path from the channel drive signals (samples x channels, metres: the drive
// of the iterated translations); DOFs without a channel (the rotations) are commanded to zero.
// Velocity and acceleration come from central differences over the whole buffer, so the
// servo's feed-forward sees them without lag. Immutable once built: the RT thread reads it
// through a pointer published atomically, and never frees it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "config/rig_config.hpp"
#include "control/servo/rig_command.hpp"

namespace shake::control::servo {

class DriveBuffer {
 public:
  /// `drive` is samples x channels in metres, channel c driving channels[c].(table, dof).
  DriveBuffer(const Eigen::MatrixXd& drive, const std::vector<config::ChannelConfig>& channels,
              int tables, double fs_hz);

  [[nodiscard]] std::int64_t samples() const noexcept { return samples_; }
  [[nodiscard]] int tables() const noexcept { return tables_; }

  /// RT-safe: the command of sample i; past the end, the last pose at rest.
  void command_at(std::int64_t i, RigCommand& out) const noexcept;

 private:
  std::int64_t samples_ = 0;
  int tables_ = 0;
  Eigen::MatrixXd q_, v_, a_;  ///< samples x (6 * tables)
};

}  // namespace shake::control::servo
