// The job thread's TablePlayer: the session's player, but once the operator asked to stop or
// abort the job, every further run is refused at once, so an identification or a campaign
// ends after the run in progress instead of starting the next one.
#pragma once

#include <atomic>

#include "daemon/jobs/session_player.hpp"

namespace shake::daemon {

class CancellablePlayer final : public TablePlayer {
 public:
  CancellablePlayer(SessionPlayer& inner, const std::atomic<RunOutcome>& cancel)
      : inner_(inner), cancel_(cancel) {}

  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                  const std::function<void(double)>& progress) override {
    const RunOutcome cancelled = cancel_.load();
    if (cancelled != RunOutcome::Pending) {
      PlayResult r;
      r.outcome = cancelled;
      r.response_g = Eigen::MatrixXd::Zero(drive_m.rows(), drive_m.cols());
      r.feedback_m = r.response_g;
      return r;
    }
    return inner_.play(kind, drive_m, progress);
  }

 private:
  SessionPlayer& inner_;
  const std::atomic<RunOutcome>& cancel_;
};

}  // namespace shake::daemon
