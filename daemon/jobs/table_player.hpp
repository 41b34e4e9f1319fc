// What the learning thread needs of the rig: play a drive, get the response.
//
// The jobs (identification, iteration, campaign) are written against this interface only;
// SessionPlayer plays on the real servo thread under the job's ticket.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

class TablePlayer {
 public:
  virtual ~TablePlayer() = default;
  /// Plays `drive_m` (samples x channels) once from hold and back; blocks until it ends.
  /// `progress` gets the fraction played; `target_g`, when given, is what the run is meant to
  /// reproduce (samples x channels, g: shown live, never used by the servo).
  virtual PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                          const std::function<void(double)>& progress,
                          const Eigen::MatrixXd* target_g) = 0;
  /// A run with no target (noise, excitation, learning runs, tests).
  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                  const std::function<void(double)>& progress) {
    return play(kind, drive_m, progress, nullptr);
  }
};

/// The rig's servo thread, for one job: every run carries the job's ticket, so that once the
/// operator stopped or aborted the job no further run of it plays.
class SessionPlayer final : public TablePlayer {
 public:
  SessionPlayer(RigSession& session, RunTicket ticket) : session_(session), ticket_(ticket) {}
  using TablePlayer::play;
  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                  const std::function<void(double)>& progress,
                  const Eigen::MatrixXd* target_g) override {
    return session_.play(kind, drive_m, ticket_, progress, target_g);
  }

 private:
  RigSession& session_;
  RunTicket ticket_;
};

}  // namespace shake::daemon
