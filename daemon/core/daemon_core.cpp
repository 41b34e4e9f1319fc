#include "daemon/core/daemon_core.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "config/rig_config.hpp"
#include "control/identify/frf_csv.hpp"
#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/core/fault_detail_of.hpp"
#include "daemon/core/permissions.hpp"
#include "daemon/core/telemetry.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/protocol/parse_request.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/state_events.hpp"
#include "daemon/station/fault_report.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;
using nlohmann::json;
using protocol::ErrorCode;

// The public face forwards to Impl (daemon_core_impl.hpp), so that its users include little.
DaemonCore::DaemonCore(RigSession& session, std::string data_dir)
    : impl_(std::make_unique<Impl>(session, std::move(data_dir))) {}
DaemonCore::~DaemonCore() = default;
void DaemonCore::attach(SocketServer& server, Telemetry& telemetry) {
  impl_->attach(server, telemetry);
}
void DaemonCore::set_previous_exit(std::string previous_exit) {
  impl_->set_previous_exit(std::move(previous_exit));
}
std::optional<std::string> DaemonCore::handle(ConnectionId conn, const PeerCredentials& peer,
                                              std::string_view line) {
  return impl_->handle(conn, peer, line);
}
void DaemonCore::on_close(ConnectionId conn) {
  impl_->on_close(conn);
}
DaemonState DaemonCore::state() const {
  return impl_->state();
}
void DaemonCore::poll() {
  impl_->poll();
}
void DaemonCore::shutdown() {
  impl_->shutdown();
}

FileIdentity DaemonCore::Impl::Caller::identity() const {
  FileIdentity who;
  if (peer == nullptr) return PeerRights::daemon();
  who.uid = peer->uid;
  who.gid = peer->gid;
  who.groups = peer->gids;
  who.user = peer->user;
  return who;
}

DaemonCore::Impl::Impl(RigSession& session, std::string data_dir)
    : session_(session), data_dir_(std::move(data_dir)) {
  current_.rig = std::make_shared<const config::RigConfig>(session.rig());
}

void DaemonCore::Impl::attach(SocketServer& server, Telemetry& telemetry) {
  server_ = &server;
  telemetry_ = &telemetry;
  events_.attach(&server);
}

DaemonCore::Impl::Current DaemonCore::Impl::current() const {
  const std::lock_guard lock(mutex_);
  return current_;
}

std::string DaemonCore::Impl::data_path(const std::string& name) const {
  return (fs::path(data_dir_) / name).string();
}

DaemonState DaemonCore::Impl::state() const {
  const StationStatus st = session_.status();
  if (st.fault != FaultCode::None) return DaemonState::Fault;
  if (const auto job = jobs_.current()) {
    switch (*job) {
      case JobKind::HydraulicsOn:
        return DaemonState::Pressurising;
      case JobKind::HydraulicsOff:
      case JobKind::Reset:
        return DaemonState::Depressurising;
      case JobKind::Valve:
        return DaemonState::Running;
      default:
        if (plays_runs(*job)) return st.run_id != 0 ? DaemonState::Running : DaemonState::Computing;
        break;
    }
  }
  if (session_.hydraulics() == HydraulicsState::High &&
      st.servo_mode != control::servo::ServoMode::Off) {
    return DaemonState::Armed;
  }
  return DaemonState::Idle;
}

void DaemonCore::Impl::poll() {
  const DaemonState s = state();
  const StationStatus st = session_.status();
  bool state_changed = false;
  bool new_fault = false;
  {
    const std::lock_guard lock(mutex_);
    state_changed = s != published_state_;
    new_fault = st.fault != FaultCode::None && st.fault != published_fault_;
    published_state_ = s;
    published_fault_ = st.fault;
  }
  if (state_changed) {
    spdlog::info("state: {}", protocol::state_name(s));
    events_.publish(protocol::StateEvent{protocol::state_name(s)});
  }
  (void)new_fault;  // the safety events below report every latch, with its evidence
  rt::Sequenced<FaultRecord> e;
  while (session_.safety_events().pop(e)) {
    const FaultRecord& f = e.value;
    if (f.escalates != FaultCode::None) {
      spdlog::error("fault escalated: {} (latched) to {}: {}", fault_name(f.escalates),
                    config::trip_action_name(f.trip.action), describe_fault(f, session_.rig()));
      events_.publish(fault_event_of(f, session_.rig()));
    } else if (f.trip.action == config::TripAction::Indicate) {
      spdlog::warn("warning: {}", describe_fault(f, session_.rig()));
      events_.publish(protocol::WarningEvent{fault_detail_of(f, session_.rig())});
    } else {
      spdlog::error("fault latched: {}", describe_fault(f, session_.rig()));
      events_.publish(fault_event_of(f, session_.rig()));
    }
  }
}

std::optional<std::string> DaemonCore::Impl::handle(ConnectionId conn, const PeerCredentials& peer,
                                                    std::string_view line) {
  protocol::ParseResult parsed = protocol::parse_request(line);
  if (const auto* e = std::get_if<protocol::Error>(&parsed.result)) {
    return protocol::reply_error(parsed.id, *e);
  }
  const auto& r = std::get<protocol::ParsedRequest>(parsed.result);
  const Caller caller{conn, r.id, &peer};
  const char* name = r.spec->name;
  if (r.spec->access == protocol::Access::MotionUsers) {
    const bool allowed = may_move(peer, current().rig->daemon);
    spdlog::info("'{}' from {}{}", name, peer.describe(), allowed ? "" : ": permission denied");
    if (!allowed) {
      return protocol::reply_error(
          r.id, {ErrorCode::PermissionDenied,
                 "'" + std::string(name) + "' " +
                     (r.spec->moves_table ? "moves the table" : "decides what the table plays") +
                     ": user " + peer.user +
                     " is not in daemon.motion_users and none of its groups is in "
                     "daemon.motion_groups"});
    }
  } else if (r.spec->id == protocol::Command::Stop || r.spec->id == protocol::Command::Abort) {
    spdlog::warn("'{}' from {}", name, peer.describe());
  }
  if (auto refused = protocol::state_refusal(r, state())) {
    return protocol::reply_error(r.id, *refused);
  }
  try {
    return dispatch(caller, r.request);
  } catch (const std::exception& e) {
    spdlog::error("'{}': {}", name, e.what());
    return protocol::reply_error(r.id, {ErrorCode::Internal, e.what()});
  }
}

DaemonCore::Impl::Reply DaemonCore::Impl::dispatch(const Caller& c,
                                                   const protocol::Request& request) {
  return std::visit([&](const auto& typed) { return on(c, typed); }, request);
}

void DaemonCore::Impl::on_close(ConnectionId conn) {
  events_.unsubscribe(conn);
  if (telemetry_ != nullptr) telemetry_->remove(conn);
}

DaemonCore::Impl::Reply DaemonCore::Impl::start(JobThread& thread, JobKind kind, const Caller& c,
                                                Work work) {
  const char* name = job_name(kind);
  if (shutting_down_) {
    return protocol::reply_error(c.id, {ErrorCode::ShuttingDown, "the daemon is shutting down"});
  }
  if (const auto running = thread.current()) {
    return protocol::reply_error(
        c.id, {ErrorCode::Busy, std::string("'") + name + "' refused: the job '" +
                                    job_name(*running) + "' is running"});
  }
  // Taken now, on the socket thread: a stop acknowledged from here on reaches every run of it.
  const RunTicket ticket = session_.ticket();
  const bool on_job_thread = &thread == &jobs_;
  const ConnectionId conn = c.conn;
  const json id = c.id;
  const bool started = thread.try_start(
      kind, [this, kind, ticket, on_job_thread, conn, id, name, work = std::move(work)] {
        JobResult result;
        try {
          result = work(ticket);
        } catch (const std::exception& e) {
          spdlog::error("{}: {}", name, e.what());
          result = JobFailed{{ErrorCode::JobFailed, e.what()}};
        }
        if (on_job_thread) depressurise_after_job();
        const std::string line = reply_line(id, result);
        const protocol::JobEvent ended{name, reply_summary(result)};
        {
          const std::lock_guard lock(mutex_);
          last_job_ = ended;
        }
        // Once the job no longer counts as running: subscribers see the state it left before its
        // end event, and the client may start the next job as soon as it has the reply.
        return JobThread::Then([this, on_job_thread, kind, conn, line, ended] {
          poll();
          events_.publish(ended);
          if (conn != 0) server_->send_reply(conn, line);
          if (!on_job_thread) return;
          // An abort that came after the job's own check: depressurise now, as a job of its own
          // (the followers of `hydraulics off` get their reply when it ends).
          if (off_after_job_.exchange(false)) {
            start(jobs_, JobKind::HydraulicsOff, Caller{}, [this](const RunTicket&) {
              session_.hydraulics_off();
              return JobResult{HydraulicsOffDone{}};
            });
          } else {
            answer_followers(kind);
          }
        });
      });
  if (!started) {
    return protocol::reply_error(
        c.id, {ErrorCode::Busy, std::string("'") + name + "' refused: a job is running"});
  }
  poll();
  return std::nullopt;
}

void DaemonCore::Impl::depressurise_after_job() {
  if (!off_after_job_.exchange(false)) return;
  jobs_.relabel(JobKind::HydraulicsOff);
  session_.hydraulics_off();
  spdlog::info("valves at null, pressure off");
}

void DaemonCore::Impl::answer_followers(JobKind ended) {
  std::vector<std::pair<ConnectionId, json>> waiting;
  {
    const std::lock_guard lock(mutex_);
    waiting.swap(followers_);
  }
  HydraulicsOffDone off;
  if (ended != JobKind::HydraulicsOff) {
    off.cancelled = ended == JobKind::HydraulicsOn ? "hydraulics on" : job_name(ended);
  }
  for (const auto& [conn, id] : waiting) server_->send_reply(conn, reply_line(id, off));
}

void DaemonCore::Impl::publish_progress(JobKind job, const std::string& stage, double fraction) {
  events_.publish(protocol::ProgressEvent{job_name(job), stage, fraction});
}

void DaemonCore::Impl::publish_campaign_event(JobKind job, const std::string& kind, json body) {
  body["job"] = job_name(job);
  // Read as the type the protocol gives it, so that what goes out is what the docs describe.
  // One that does not fit is logged and left out: it is called from within the runs, which a
  // display must not end (the tests read every kind through these types).
  try {
    if (kind == protocol::ProgressEvent::kEvent) {
      events_.publish(protocol::decode<protocol::ProgressEvent>(body));
    } else if (kind == protocol::RunEvent::kEvent) {
      const auto run = protocol::decode<protocol::RunEvent>(body);
      spdlog::info("{}: {} run {}", run.job, run.kind, run.k);
      events_.publish(run);
    } else if (kind == protocol::IterationEvent::kEvent) {
      const auto it = protocol::decode<protocol::IterationEvent>(body);
      const double worst =
          it.rmse_rel.empty() ? 0.0 : *std::max_element(it.rmse_rel.begin(), it.rmse_rel.end());
      spdlog::info("{}: iteration {} done, {} table runs, worst relative RMSE {:.1f} %", it.job,
                   it.k, it.table_runs, 100 * worst);
      events_.publish(it);
    } else {
      spdlog::error("{}: the campaign's '{}' event has no type in the protocol", job_name(job),
                    kind);
    }
  } catch (const protocol::WireError& e) {
    spdlog::error("{}: the campaign's '{}' event does not fit the protocol: {}", job_name(job),
                  kind, e.what());
  }
}

void DaemonCore::Impl::save_current_frf(const control::Frf& frf) {
  // The iteration jobs take the FRF as a file; keep the current one in the data folder.
  const PeerRights daemon_rights(PeerRights::daemon());
  fs::create_directories(data_dir_);
  const std::string path = data_path("current_frf.csv");
  control::save_frf_csv(path, frf);  // atomically, never through a planted symlink
}

void DaemonCore::Impl::shutdown() {
  shutting_down_ = true;
  if (session_.status().run_id != 0) spdlog::info("shutdown: ramping the run down");
  session_.request_stop();
  if (jobs_.current() == JobKind::HydraulicsOn) session_.cut_supply();
  jobs_.wait_idle();
  files_.wait_idle();
  session_.shutdown();
}

}  // namespace shake::daemon
