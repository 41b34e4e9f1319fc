#include "daemon/core/daemon_core.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "daemon/core/permissions.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/core/servo_settings.hpp"
#include "daemon/core/signal_select.hpp"
#include "daemon/rt/latency_json.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;

DaemonCore::DaemonCore(RigSession& session, std::string data_dir)
    : session_(session),
      data_dir_(std::move(data_dir)),
      session_player_(session),
      player_(session_player_, cancel_),
      rig_(session.rig()) {}

void DaemonCore::attach(SocketServer& server, Telemetry& telemetry) {
  server_ = &server;
  telemetry_ = &telemetry;
  events_.attach(&server);
}

DaemonState DaemonCore::state() const {
  const StationStatus st = session_.status();
  if (st.fault != FaultCode::None) return DaemonState::Fault;
  const auto job = jobs_.current();
  if (job && *job != "hydraulics" && *job != "reset") {
    return st.run_id != 0 ? DaemonState::Running : DaemonState::Computing;
  }
  if (session_.hydraulics() == HydraulicsState::High &&
      st.servo_mode != control::servo::ServoMode::Off) {
    return DaemonState::Armed;
  }
  return DaemonState::Idle;
}

void DaemonCore::poll() {
  const DaemonState s = state();
  const FaultCode fault = session_.status().fault;
  bool state_changed = false;
  bool new_fault = false;
  {
    const std::lock_guard lock(mutex_);
    state_changed = s != published_state_;
    new_fault = fault != FaultCode::None && fault != published_fault_;
    published_state_ = s;
    published_fault_ = fault;
  }
  if (state_changed) {
    spdlog::info("state: {}", state_name(s));
    events_.publish("state", {{"state", state_name(s)}});
  }
  if (new_fault) {
    const StationStatus st = session_.status();
    std::string where =
        st.fault_actuator >= 0 ? " at actuator " + std::to_string(st.fault_actuator) : "";
    spdlog::error("fault latched: {}{}", fault_name(fault), where);
    events_.publish("fault", {{"fault", fault_name(fault)}, {"actuator", st.fault_actuator}});
  }
}

std::optional<std::string> DaemonCore::handle(ConnectionId conn, const PeerCredentials& peer,
                                              const Request& r) {
  if (r.spec->moves_table) {
    const bool allowed = may_move(peer, rig_.daemon);
    spdlog::info("'{}' from {}{}", r.cmd, peer.describe(), allowed ? "" : ": permission denied");
    if (!allowed) {
      return reply_error(r.id, "permission_denied",
                         "'" + r.cmd + "' moves the table: user " + peer.user +
                             " is not in daemon.motion_users and none of its groups is in "
                             "daemon.motion_groups");
    }
  }
  if (auto why = refusal(state(), r.cmd)) return reply_error(r.id, "wrong_state", *why);
  if (r.cmd == "status") return status(r);
  if (r.cmd == "subscribe") return subscribe(conn, r);
  if (r.cmd == "monitor") return monitor(conn, r);
  if (r.cmd == "set") return set(r);
  if (r.cmd == "save-frf") return save_frf(r);
  if (r.cmd == "load-frf") return load_frf(r);
  if (r.cmd == "load-reference") return load_reference(r);
  if (r.cmd == "stop") return stop(r);
  if (r.cmd == "abort") return abort(r);
  if (r.cmd == "hydraulics") return hydraulics(conn, r);
  if (r.cmd == "identify") return identify(conn, r);
  if (r.cmd == "play") return play(conn, r);
  if (r.cmd == "iterate") return iterate(conn, r);
  if (r.cmd == "campaign") return campaign(conn, r);
  if (r.cmd == "reset") return reset(conn, r);
  return reply_error(r.id, "unknown_command", "'" + r.cmd + "' has no handler");
}

void DaemonCore::on_close(ConnectionId conn) {
  events_.unsubscribe(conn);
  if (telemetry_ != nullptr) telemetry_->remove(conn);
}

DaemonCore::Reply DaemonCore::status(const Request& r) const {
  const StationStatus st = session_.status();
  const auto job = jobs_.current();
  json body = {
      {"state", state_name(state())},
      {"hydraulics", hydraulics_name(session_.hydraulics())},
      {"job", job ? json(*job) : json(nullptr)},
      {"fault", st.fault == FaultCode::None ? json(nullptr) : json(fault_name(st.fault))},
      {"servo_mode", control::servo::mode_name(st.servo_mode)},
      {"rig", session_.rig().name},
      {"virtual_time", session_.virtual_time()},
      {"tick", st.tick},
      {"time_s", st.time_s},
      {"supply_pressure_mpa", st.supply_pressure_pa / 1e6},
      {"run", st.run_id == 0 ? json(nullptr) : json{{"id", st.run_id}, {"index", st.run_index}}},
      {"loop", rt::to_json(session_.latency(), st.fault == FaultCode::Deadline)}};
  if (telemetry_ != nullptr) {
    body["samples"] = {{"records", telemetry_->records()}, {"gaps", telemetry_->gaps()}};
  }
  const std::lock_guard lock(mutex_);
  body["reference"] = reference_ ? json{{"source", reference_source_},
                                        {"samples", reference_->g.rows()},
                                        {"duration_s", reference_->duration_s()}}
                                 : json(nullptr);
  body["frf"] = frf_ ? json{{"source", frf_source_}, {"lines", frf_->f_hz.size()}} : json(nullptr);
  body["drive"] = drive_ ? json{{"source", drive_source_}} : json(nullptr);
  body["last_job"] = last_job_;
  return reply_ok(r.id, body);
}

DaemonCore::Reply DaemonCore::subscribe(ConnectionId conn, const Request& r) {
  events_.subscribe(conn);
  server_->set_streaming(conn, true);
  return reply_ok(r.id, {{"subscribed", true}, {"state", state_name(state())}});
}

DaemonCore::Reply DaemonCore::monitor(ConnectionId conn, const Request& r) {
  if (telemetry_->monitors_of(conn) >= Telemetry::kMaxMonitorsPerConnection) {
    return reply_error(r.id, "busy",
                       "this connection has " +
                           std::to_string(Telemetry::kMaxMonitorsPerConnection) +
                           " monitor streams open already: let one end, or use another connection");
  }
  MonitorRequest m;
  m.connection = conn;
  const double fs = session_.rig().fs_hz;
  const auto rate_field = r.args.find("rate_hz");
  const double rate =
      rate_field == r.args.end() || rate_field->is_null() ? 50.0 : rate_field->get<double>();
  if (!(rate > 0.0) || rate > fs) {
    return reply_error(r.id, "bad_value",
                       "rate_hz must be in (0, " + std::to_string(static_cast<int>(fs)) + "]");
  }
  if (r.args.contains("duration_s") && !r.args["duration_s"].is_null()) {
    const double d = r.args["duration_s"].get<double>();
    if (!(d > 0.0) || !std::isfinite(d))
      return reply_error(r.id, "bad_value", "duration_s must be > 0");
    m.duration_s = d;
  }
  for (const auto& name : r.args["signals"]) {
    const auto found = find_signal(session_.rig(), name.get<std::string>());
    if (!found.ref) return reply_error(r.id, "bad_value", found.error);
    m.names.push_back(name.get<std::string>());
    m.signals.push_back(*found.ref);
  }
  if (m.signals.empty())
    return reply_error(r.id, "bad_value", "signals must name at least one signal");
  m.decimation = static_cast<std::uint64_t>(std::max(1.0, std::round(fs / rate)));
  json body = {{"signals", m.names},
               {"rate_hz", fs / static_cast<double>(m.decimation)},
               {"decimation", m.decimation}};
  // The reply goes out before the first sample: both are queued on this connection in order.
  std::string reply = reply_ok(r.id, body);
  server_->send(conn, reply);
  server_->set_streaming(conn, true);
  telemetry_->add_monitor(std::move(m));
  return std::string();
}

DaemonCore::Reply DaemonCore::set(const Request& r) {
  const std::string path = r.args["path"].get<std::string>();
  const double value = r.args["value"].get<double>();
  const std::lock_guard lock(mutex_);
  config::RigConfig next = rig_;
  const SettingChange change = apply_setting(next, path, value);
  if (!change.error.empty()) return reply_error(r.id, "bad_value", change.error);
  // Prepared here, off the RT thread; the servo thread swaps it in between two ticks.
  if (change.servo) session_.set_gains(control::servo::ServoGains::from_config(next.servo));
  rig_ = std::move(next);
  spdlog::info("set {} = {} (was {})", path, value, change.old_value);
  return reply_ok(r.id, {{"path", path},
                         {"value", value},
                         {"old", change.old_value},
                         {"applies", change.servo ? "now" : "to the next run"}});
}

DaemonCore::Reply DaemonCore::save_frf(const Request& r) {
  const std::string path = r.args["path"].get<std::string>();
  const std::lock_guard lock(mutex_);
  if (!frf_) return reply_error(r.id, "no_frf", "no FRF: identify, or load-frf first");
  try {
    const std::string tmp = path + ".tmp";
    control::save_frf_csv(tmp, *frf_);
    fs::rename(tmp, path);
  } catch (const std::exception& e) {
    return reply_error(r.id, "bad_file", path + ": " + e.what());
  }
  return reply_ok(r.id, {{"path", path}});
}

DaemonCore::Reply DaemonCore::load_frf(const Request& r) {
  const std::string path = r.args["path"].get<std::string>();
  control::Frf frf;
  try {
    const std::lock_guard lock(mutex_);
    frf = load_rig_frf(rig_, path);
  } catch (const std::exception& e) {
    return reply_error(r.id, "bad_file", e.what());
  }
  const std::lock_guard lock(mutex_);
  frf_ = std::move(frf);
  frf_source_ = path;
  save_current_frf();
  return reply_ok(r.id, {{"path", path}, {"lines", frf_->f_hz.size()}, {"outputs", frf_->outputs}});
}

DaemonCore::Reply DaemonCore::load_reference(const Request& r) {
  const std::string path = r.args["path"].get<std::string>();
  std::optional<std::string> channel;
  if (r.args.contains("channel") && !r.args["channel"].is_null()) {
    channel = r.args["channel"].get<std::string>();
  }
  LoadedReference loaded;
  try {
    const std::lock_guard lock(mutex_);
    loaded = load_rig_reference(rig_, path, channel);
  } catch (const std::exception& e) {
    return reply_error(r.id, "bad_file", e.what());
  }
  if (!loaded.fits) {
    return reply_error(r.id, "bad_file",
                       path + ": the reference does not fit the table:\n" + loaded.fit_report);
  }
  const std::lock_guard lock(mutex_);
  reference_ = loaded.reference;
  reference_source_ = loaded.source;
  return reply_ok(r.id, {{"source", loaded.source},
                         {"channels", loaded.reference.channels},
                         {"samples", loaded.reference.g.rows()},
                         {"fs_hz", loaded.reference.fs_hz},
                         {"duration_s", loaded.reference.duration_s()},
                         {"conditioned", loaded.conditioned_here ? "here" : "already"}});
}

DaemonCore::Reply DaemonCore::stop(const Request& r) {
  const auto job = jobs_.current();
  cancel_ = RunOutcome::Stopped;
  if (session_.status().run_id != 0) session_.stop();
  spdlog::info("stop: ending {} with a ramp-down", job.value_or("the run"));
  return reply_ok(r.id, {{"stopping", job ? json(*job) : json(nullptr)}});
}

DaemonCore::Reply DaemonCore::abort(const Request& r) {
  const auto job = jobs_.current();
  cancel_ = RunOutcome::Aborted;
  session_.abort();
  spdlog::warn("abort: valves ramp to null{}", job ? ", ending " + *job : "");
  if (job) {
    off_after_job_ = true;  // the job thread turns the pressure off once the job ended
  } else {
    jobs_.try_start("hydraulics", [this] {
      session_.hydraulics_off();
      return JobThread::Then{};
    });
  }
  return reply_ok(r.id, {{"aborted", job ? json(*job) : json(nullptr)}});
}

void DaemonCore::save_current_frf() {
  // The iteration jobs take the FRF as a file; keep the current one in the data folder.
  fs::create_directories(data_dir_);
  const std::string path = (fs::path(data_dir_) / "current_frf.csv").string();
  control::save_frf_csv(path + ".tmp", *frf_);
  fs::rename(path + ".tmp", path);
}

void DaemonCore::shutdown() {
  shutting_down_ = true;
  cancel_ = RunOutcome::Stopped;
  if (session_.status().run_id != 0) {
    spdlog::info("shutdown: ramping the run down");
    session_.stop();
  }
  jobs_.wait_idle();
  session_.shutdown();
}

}  // namespace shake::daemon
