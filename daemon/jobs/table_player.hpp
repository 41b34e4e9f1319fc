// What the learning thread needs of the rig: play a drive, get the response.
//
// RigSession (the real servo thread on a backend) implements it; the jobs (identification,
// iteration, campaign) are written against this interface only.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "daemon/station/play_run.hpp"

namespace shake::daemon {

struct PlayResult {
  RunOutcome outcome = RunOutcome::Pending;
  Eigen::MatrixXd response_g;  ///< samples x channels (zeros past the point reached)
  Eigen::MatrixXd feedback_m;  ///< samples x channels
  std::int64_t samples_played = 0;
};

class TablePlayer {
 public:
  virtual ~TablePlayer() = default;
  /// Plays `drive_m` (samples x channels) once from hold and back; blocks until it ends.
  /// `progress` gets the fraction played.
  virtual PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                          const std::function<void(double)>& progress) = 0;
};

}  // namespace shake::daemon
