// TablePlayer on the real servo thread: each play() builds a PlayRun (drive + preallocated
// record) off the RT path, hands it to the RigSession and waits for its end.
#pragma once

#include <atomic>

#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

class SessionPlayer final : public TablePlayer {
 public:
  explicit SessionPlayer(RigSession& session) : session_(session) {}

  PlayResult play(RunKind kind, const Eigen::MatrixXd& drive_m,
                  const std::function<void(double)>& progress) override {
    auto run = std::make_unique<PlayRun>(next_id_.fetch_add(1), kind, drive_m, session_.rig());
    PlayResult result;
    result.outcome = session_.play(*run, progress);
    result.samples_played = run->progress.load(std::memory_order_acquire);
    result.response_g = std::move(run->response_g);
    result.feedback_m = std::move(run->feedback_m);
    return result;
  }

 private:
  RigSession& session_;
  std::atomic<std::uint32_t> next_id_{1};
};

}  // namespace shake::daemon
