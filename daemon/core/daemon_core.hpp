// The daemon core: the operator commands of protocol.hpp on top of one RigSession.
//
// handle() runs on the socket thread and never waits for a run: it checks permission (motion
// commands), the state guard (daemon_state.hpp) and the request's files, then either answers
// at once or hands the work to the one job thread, whose result comes back as the deferred
// reply. The state is derived, not stored: Fault when the servo thread latched one; Running
// / Computing while a job that moves the table is between or inside runs; Armed at high
// pressure with the servo holding; Idle otherwise. State changes and faults are published to
// subscribers by poll() (the supervisor calls it every few tens of milliseconds).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "config/rig_config.hpp"
#include "control/identify/frf.hpp"
#include "control/reference/reference.hpp"
#include "daemon/core/cancellable_player.hpp"
#include "daemon/core/event_hub.hpp"
#include "daemon/core/job_thread.hpp"
#include "daemon/core/telemetry.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/lib/daemon_state.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

class DaemonCore {
 public:
  DaemonCore(RigSession& session, std::string data_dir);
  DaemonCore(const DaemonCore&) = delete;
  DaemonCore& operator=(const DaemonCore&) = delete;

  void attach(SocketServer& server, Telemetry& telemetry);
  /// The socket server's handler (socket thread).
  std::optional<std::string> handle(ConnectionId conn, const PeerCredentials& peer,
                                    const Request& request);
  void on_close(ConnectionId conn);

  [[nodiscard]] DaemonState state() const;
  /// Publishes state changes and newly latched faults (supervisor thread).
  void poll();
  /// SIGTERM: ramp any run down, let the job end, valves to null, pressure off.
  void shutdown();

 private:
  using Reply = std::optional<std::string>;
  using Job = std::function<std::string()>;  ///< returns the reply line

  // immediate commands (daemon_core.cpp)
  Reply status(const Request& r) const;
  Reply subscribe(ConnectionId conn, const Request& r);
  Reply monitor(ConnectionId conn, const Request& r);
  Reply set(const Request& r);
  Reply save_frf(const Request& r);
  Reply load_frf(const Request& r);
  Reply load_reference(const Request& r);
  Reply stop(const Request& r);
  Reply abort(const Request& r);
  // job commands (core_jobs.cpp)
  Reply hydraulics(ConnectionId conn, const Request& r);
  Reply identify(ConnectionId conn, const Request& r);
  Reply play(ConnectionId conn, const Request& r);
  Reply iterate(ConnectionId conn, const Request& r);
  Reply campaign(ConnectionId conn, const Request& r);
  Reply reset(ConnectionId conn, const Request& r);
  /// Runs `job` on the job thread; its reply goes to `conn`. Refuses when a job runs.
  Reply start_job(ConnectionId conn, const json& id, const std::string& name, Job job);
  /// A campaign on the job thread (new or resumed), with the drive and FRF kept after.
  Job campaign_job(const json& id, CampaignSpec spec, bool resume);
  void publish_job_event(const std::string& job, const std::string& kind, json body);
  void save_current_frf();

  RigSession& session_;
  std::string data_dir_;
  SocketServer* server_ = nullptr;
  Telemetry* telemetry_ = nullptr;
  EventHub events_;
  SessionPlayer session_player_;
  std::atomic<RunOutcome> cancel_{RunOutcome::Pending};
  CancellablePlayer player_;
  std::atomic<bool> off_after_job_{false};  ///< abort: pressure off once the job ended
  std::atomic<bool> shutting_down_{false};

  mutable std::mutex mutex_;  ///< everything below
  config::RigConfig rig_;     ///< with the operator's `set` changes
  std::optional<control::Reference> reference_;
  std::string reference_source_;
  std::optional<control::Frf> frf_;
  std::string frf_source_;
  std::optional<Eigen::MatrixXd> drive_;
  std::string drive_source_;
  json last_job_;
  DaemonState published_state_ = DaemonState::Idle;
  FaultCode published_fault_ = FaultCode::None;
  int job_serial_ = 0;

  // the job thread last, so that it is joined before the members its jobs use go
  JobThread jobs_;
};

}  // namespace shake::daemon
