#include "control/servo/drive_buffer.hpp"

#include <algorithm>
#include <stdexcept>

namespace shake::control::servo {

DriveBuffer::DriveBuffer(const Eigen::MatrixXd& drive,
                         const std::vector<config::ChannelConfig>& channels, int tables,
                         double fs_hz)
    : samples_(drive.rows()), tables_(std::min(tables, kMaxTables)) {
  if (drive.cols() != static_cast<Eigen::Index>(channels.size())) {
    throw std::invalid_argument("drive has " + std::to_string(drive.cols()) +
                                " channels, the rig iterates " + std::to_string(channels.size()));
  }
  if (samples_ < 1) throw std::invalid_argument("drive is empty");
  const Eigen::Index cols = 6 * tables_;
  q_ = Eigen::MatrixXd::Zero(samples_, cols);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const auto& ch = channels[c];
    if (ch.table >= tables_) continue;
    q_.col(6 * ch.table + static_cast<int>(ch.dof)) = drive.col(static_cast<Eigen::Index>(c));
  }
  // Central differences inside, one-sided at the ends (drives start and end at rest anyway).
  v_ = Eigen::MatrixXd::Zero(samples_, cols);
  a_ = Eigen::MatrixXd::Zero(samples_, cols);
  if (samples_ >= 3) {
    const Eigen::Index n = samples_;
    v_.middleRows(1, n - 2) = (q_.bottomRows(n - 2) - q_.topRows(n - 2)) * (0.5 * fs_hz);
    a_.middleRows(1, n - 2) =
        (q_.bottomRows(n - 2) - 2.0 * q_.middleRows(1, n - 2) + q_.topRows(n - 2)) *
        (fs_hz * fs_hz);
    v_.row(0) = (q_.row(1) - q_.row(0)) * fs_hz;
    v_.row(n - 1) = (q_.row(n - 1) - q_.row(n - 2)) * fs_hz;
  }
}

void DriveBuffer::command_at(std::int64_t i, RigCommand& out) const noexcept {
  const bool past_end = i >= samples_;
  const Eigen::Index row = static_cast<Eigen::Index>(std::clamp<std::int64_t>(i, 0, samples_ - 1));
  for (int t = 0; t < tables_; ++t) {
    auto& cmd = out[static_cast<std::size_t>(t)];
    cmd.q = q_.row(row).segment<6>(6 * t).transpose();
    if (past_end) {
      cmd.v.setZero();
      cmd.a.setZero();
    } else {
      cmd.v = v_.row(row).segment<6>(6 * t).transpose();
      cmd.a = a_.row(row).segment<6>(6 * t).transpose();
    }
  }
}

}  // namespace shake::control::servo
