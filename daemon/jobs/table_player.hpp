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
  /// `progress` gets the fraction played.
  virtual PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                          const std::function<void(double)>& progress) = 0;
};

/// The rig's servo thread, for one job: every run carries the job's ticket, so that once the
/// operator stopped or aborted the job no further run of it plays.
class SessionPlayer final : public TablePlayer {
 public:
  SessionPlayer(RigSession& session, RunTicket ticket) : session_(session), ticket_(ticket) {}
  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                  const std::function<void(double)>& progress) override {
    return session_.play(kind, drive_m, ticket_, progress);
  }

 private:
  RigSession& session_;
  RunTicket ticket_;
};

}  // namespace shake::daemon
