// What DaemonCore holds and its handlers, one per request type: for daemon/core's .cpp files
// only (daemon_core.hpp is what the rest of the daemon sees).
//
//   daemon_core.cpp         the line -> typed request -> guards -> dispatch; jobs; poll
//   immediate_commands.cpp  status, subscribe, monitor, set, stop, abort (socket thread)
//   file_commands.cpp       save-frf, load-frf, load-reference (file thread)
//   job_commands.cpp        hydraulics, identify, play, iterate, campaign, reset (job thread)
//   valve_command.cpp       valve (job thread, commissioning)
//   friction_command.cpp    friction (job thread, tuning)
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/core/daemon_core.hpp"
#include "daemon/core/event_hub.hpp"
#include "daemon/core/job_kind.hpp"
#include "daemon/core/job_results.hpp"
#include "daemon/core/job_thread.hpp"
#include "daemon/core/peer_rights.hpp"
#include "daemon/protocol/job_events.hpp"
#include "daemon/protocol/requests.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::config {
struct RigConfig;
}
namespace shake::control {
struct Frf;
struct Reference;
}  // namespace shake::control

namespace shake::daemon {

struct CampaignSpec;
struct HydraulicsOn;

class DaemonCore::Impl {
 public:
  Impl(RigSession& session, std::string data_dir);

  void attach(SocketServer& server, Telemetry& telemetry);
  void set_previous_exit(std::string previous_exit) { previous_exit_ = std::move(previous_exit); }
  std::optional<std::string> handle(ConnectionId conn, const PeerCredentials& peer,
                                    std::string_view line);
  void on_close(ConnectionId conn);
  [[nodiscard]] DaemonState state() const;
  void poll();
  void shutdown();

 private:
  using Reply = std::optional<std::string>;
  /// Who asked, where the answer goes.
  struct Caller {
    ConnectionId conn = 0;  ///< 0: nobody waits for the reply
    nlohmann::json id;
    const PeerCredentials* peer = nullptr;
    [[nodiscard]] FileIdentity identity() const;
  };
  using Work = std::function<JobResult(const RunTicket&)>;

  /// What operators loaded or the last job made (shared, immutable once published).
  struct Current {
    std::shared_ptr<const config::RigConfig> rig;  ///< with the operator's `set` changes
    std::shared_ptr<const control::Reference> reference;
    std::string reference_source;
    std::shared_ptr<const control::Frf> frf;
    std::string frf_source;
    std::shared_ptr<const Eigen::MatrixXd> drive;
    std::string drive_source;
  };

  Reply dispatch(const Caller& c, const protocol::Request& request);
  // immediate (immediate_commands.cpp)
  Reply on(const Caller& c, const protocol::StatusRequest& r);
  Reply on(const Caller& c, const protocol::SubscribeRequest& r);
  Reply on(const Caller& c, const protocol::MonitorRequest& r);
  Reply on(const Caller& c, const protocol::SetRequest& r);
  Reply on(const Caller& c, const protocol::StopRequest& r);
  Reply on(const Caller& c, const protocol::AbortRequest& r);
  // files (file_commands.cpp)
  Reply on(const Caller& c, const protocol::SaveFrfRequest& r);
  Reply on(const Caller& c, const protocol::LoadFrfRequest& r);
  Reply on(const Caller& c, const protocol::LoadReferenceRequest& r);
  // jobs (job_commands.cpp)
  Reply on(const Caller& c, const protocol::HydraulicsRequest& r);
  Reply on(const Caller& c, const protocol::IdentifyRequest& r);
  Reply on(const Caller& c, const protocol::PlayRequest& r);
  Reply on(const Caller& c, const protocol::IterateRequest& r);
  Reply on(const Caller& c, const protocol::CampaignRequest& r);
  Reply on(const Caller& c, const protocol::ResetRequest& r);
  /// `hydraulics low`: the low stage with the servo off (commissioning).
  Reply hydraulics_low(const Caller& c);
  /// How `hydraulics on` or `low` (`stage`) ended, logged, as the job's result.
  JobResult pressurised(const char* stage, const HydraulicsOn& r);
  // commissioning (valve_command.cpp)
  Reply on(const Caller& c, const protocol::ValveRequest& r);
  // tuning (friction_command.cpp)
  Reply on(const Caller& c, const protocol::FrictionRequest& r);

  /// Runs `work` on `thread` (the job or file thread) with the ticket of this moment; its
  /// result is the reply to `c`. Refuses with `busy` when that thread has a job.
  Reply start(JobThread& thread, JobKind kind, const Caller& c, Work work);
  /// A campaign on the job thread: new (files of `request` read here), resumed, or of the
  /// loaded reference (`iterate`: `spec` complete, `request` without a reference). Keeps the
  /// last control drive and the campaign's FRF as the current ones.
  JobResult run_campaign(CampaignSpec spec, const protocol::CampaignRequest& request,
                         const RunTicket& ticket);
  /// Depressurise now from the job thread (after an abort or `hydraulics off` during a job).
  void depressurise_after_job();
  /// `hydraulics off` requests that waited for the job `ended`: the pressure is off now.
  void answer_followers(JobKind ended);
  /// A run's progress (identify, play), logged and published.
  void publish_progress(JobKind job, const std::string& stage, double fraction);
  /// An event of the campaign (daemon/jobs writes its events as JSON: it cannot see the
  /// protocol) read as the protocol's type, logged and published.
  void publish_campaign_event(JobKind job, const std::string& kind, nlohmann::json body);
  /// The FRF in use as data_dir/current_frf.csv (with the daemon's rights).
  void save_current_frf(const control::Frf& frf);
  [[nodiscard]] Current current() const;
  [[nodiscard]] std::string data_path(const std::string& name) const;

  RigSession& session_;
  std::string data_dir_;
  SocketServer* server_ = nullptr;
  Telemetry* telemetry_ = nullptr;
  EventHub events_;
  std::atomic<bool> off_after_job_{false};  ///< abort / hydraulics off: depressurise at the end
  std::atomic<bool> shutting_down_{false};
  std::atomic<int> serial_{0};

  mutable std::mutex mutex_;  ///< everything below; held only to copy or swap, never for work
  Current current_;
  std::optional<protocol::JobEvent> last_job_;
  std::string previous_exit_ = "unknown";  ///< set before the socket serves, then read only
  /// `hydraulics off` requests waiting for the running job to end (connection, request id).
  std::vector<std::pair<ConnectionId, nlohmann::json>> followers_;
  DaemonState published_state_ = DaemonState::Idle;
  FaultCode published_fault_ = FaultCode::None;

  // the worker threads last, so that they are joined before the members their jobs use go
  JobThread files_{"file"};
  JobThread jobs_{"job"};
};

}  // namespace shake::daemon
