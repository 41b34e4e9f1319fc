#include "daemon/core/daemon_core.hpp"

#include "daemon/station/fault_report.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "daemon/core/permissions.hpp"
#include "daemon/protocol/replies.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;
using nlohmann::json;
using protocol::ErrorCode;

FileIdentity DaemonCore::Caller::identity() const {
  FileIdentity who;
  if (peer == nullptr) return PeerRights::daemon();
  who.uid = peer->uid;
  who.gid = peer->gid;
  who.groups = peer->gids;
  who.user = peer->user;
  return who;
}

DaemonCore::DaemonCore(RigSession& session, std::string data_dir)
    : session_(session), data_dir_(std::move(data_dir)) {
  current_.rig = std::make_shared<const config::RigConfig>(session.rig());
}

void DaemonCore::attach(SocketServer& server, Telemetry& telemetry) {
  server_ = &server;
  telemetry_ = &telemetry;
  events_.attach(&server);
}

DaemonCore::Current DaemonCore::current() const {
  const std::lock_guard lock(mutex_);
  return current_;
}

std::string DaemonCore::data_path(const std::string& name) const {
  return (fs::path(data_dir_) / name).string();
}

DaemonState DaemonCore::state() const {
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

void DaemonCore::poll() {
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
    events_.publish("state", {{"state", protocol::state_name(s)}});
  }
  (void)new_fault;  // the safety events below report every latch, with its evidence
  rt::Sequenced<FaultRecord> e;
  while (session_.safety_events().pop(e)) {
    const FaultRecord& f = e.value;
    json body = fault_json(f, session_.rig());
    if (f.trip.action == config::TripAction::Indicate) {
      spdlog::warn("warning: {}", describe_fault(f, session_.rig()));
      events_.publish("warning", std::move(body));
    } else {
      spdlog::error("fault latched: {}", describe_fault(f, session_.rig()));
      // "actuator" stays the index the event always carried; the name goes beside it.
      body["actuator_name"] = body["actuator"];
      body["actuator"] = f.trip.actuator;
      events_.publish("fault", std::move(body));
    }
  }
}

std::optional<std::string> DaemonCore::handle(ConnectionId conn, const PeerCredentials& peer,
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

DaemonCore::Reply DaemonCore::dispatch(const Caller& c, const protocol::Request& request) {
  return std::visit([&](const auto& typed) { return on(c, typed); }, request);
}

void DaemonCore::on_close(ConnectionId conn) {
  events_.unsubscribe(conn);
  if (telemetry_ != nullptr) telemetry_->remove(conn);
}

DaemonCore::Reply DaemonCore::start(JobThread& thread, JobKind kind, const Caller& c, Work work) {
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
  const bool started = thread.try_start(kind, [this, kind, ticket, on_job_thread, conn, id, name,
                                               work = std::move(work)] {
    JobResult result;
    try {
      result = work(ticket);
    } catch (const std::exception& e) {
      spdlog::error("{}: {}", name, e.what());
      result = JobFailed{{ErrorCode::JobFailed, e.what()}};
    }
    if (on_job_thread) depressurise_after_job();
    const std::string line = reply_line(id, result);
    const json summary = reply_summary(result);
    {
      const std::lock_guard lock(mutex_);
      last_job_ = {{"job", name}, {"reply", summary}};
    }
    // Once the job no longer counts as running: subscribers see the state it left before its
    // end event, and the client may start the next job as soon as it has the reply.
    return JobThread::Then([this, on_job_thread, kind, conn, name, line, summary] {
      poll();
      events_.publish("job", {{"job", name}, {"reply", summary}});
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

void DaemonCore::depressurise_after_job() {
  if (!off_after_job_.exchange(false)) return;
  jobs_.relabel(JobKind::HydraulicsOff);
  session_.hydraulics_off();
  spdlog::info("valves at null, pressure off");
}

void DaemonCore::answer_followers(JobKind ended) {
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

void DaemonCore::publish_job_event(JobKind job, const std::string& kind, json body) {
  if (kind == "iteration") {
    double worst = 0;
    for (const auto& v : body["rmse_rel"]) worst = std::max(worst, v.get<double>());
    spdlog::info("{}: iteration {} done, {} table runs, worst relative RMSE {:.1f} %",
                 job_name(job), body["k"].get<int>(), body["table_runs"].get<int>(), 100 * worst);
  } else if (kind == "run") {
    spdlog::info("{}: {} run {}", job_name(job), body["kind"].get<std::string>(),
                 body["k"].get<int>());
  }
  body["job"] = job_name(job);
  events_.publish(kind, std::move(body));
}

void DaemonCore::save_current_frf(const control::Frf& frf) {
  // The iteration jobs take the FRF as a file; keep the current one in the data folder.
  const PeerRights daemon_rights(PeerRights::daemon());
  fs::create_directories(data_dir_);
  const std::string path = data_path("current_frf.csv");
  control::save_frf_csv(path + ".tmp", frf);
  fs::rename(path + ".tmp", path);
}

void DaemonCore::shutdown() {
  shutting_down_ = true;
  if (session_.status().run_id != 0) spdlog::info("shutdown: ramping the run down");
  session_.request_stop();
  if (jobs_.current() == JobKind::HydraulicsOn) session_.cut_supply();
  jobs_.wait_idle();
  files_.wait_idle();
  session_.shutdown();
}

}  // namespace shake::daemon
