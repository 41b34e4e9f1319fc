// The commands answered at once on the socket thread: status, subscribe, monitor, set, stop,
// abort. None of them waits on another thread: they read atomics, copy what the core holds,
// or leave a request where the servo or job thread picks it up.
#include <spdlog/spdlog.h>

#include <cmath>
#include <sstream>

#include "config/rig_config.hpp"
#include "control/identify/frf.hpp"
#include "control/reference/reference.hpp"
#include "control/tuning/loop_stability.hpp"
#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/core/fault_detail_of.hpp"
#include "daemon/core/loop_status_of.hpp"
#include "daemon/core/permissions.hpp"
#include "daemon/core/servo_settings.hpp"
#include "daemon/core/signal_select.hpp"
#include "daemon/core/telemetry.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/protocol/immediate_replies.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/status_reply.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {
using protocol::ErrorCode;
using protocol::reply_error;
using protocol::reply_ok;

namespace {

std::optional<std::string> name_of_job(const std::optional<JobKind>& job) {
  if (!job) return std::nullopt;
  return job_name(*job);
}

}  // namespace

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::StatusRequest&) {
  const StationStatus st = session_.status();
  const bool faulted = st.fault != FaultCode::None;
  protocol::StatusReply r;
  r.state = protocol::state_name(state());
  r.hydraulics = hydraulics_name(session_.hydraulics());
  r.job = name_of_job(jobs_.current());
  r.file_job = name_of_job(files_.current());
  if (faulted) {
    r.fault = fault_name(st.fault);
    r.fault_detail = fault_detail_of(st.fault_record, session_.rig());
  }
  r.warnings = st.warnings;
  if (st.warnings != 0) r.last_warning = fault_detail_of(st.last_warning, session_.rig());
  r.supply_stage = control::safety::supply_stage_name(st.supply_stage);
  r.servo_mode = control::servo::mode_name(st.servo_mode);
  r.rig = session_.rig().name;
  r.previous_exit = previous_exit_;
  r.virtual_time = session_.virtual_time();
  r.tick = st.tick;
  r.time_s = st.time_s;
  r.supply_pressure_mpa = st.supply_pressure_pa / 1e6;
  if (st.run_id != 0) r.run = protocol::RunPosition{st.run_id, st.run_index};
  r.loop = loop_status_of(session_.latency(), st.fault == FaultCode::Deadline, session_.io_stats());
  if (st.fault == FaultCode::Io) r.backend_error = session_.backend_error();
  if (telemetry_ != nullptr)
    r.samples = protocol::SampleCounts{telemetry_->records(), telemetry_->gaps()};
  const Current now = current();
  if (now.reference) {
    r.reference = protocol::CurrentReference{now.reference_source, now.reference->g.rows(),
                                             now.reference->duration_s()};
  }
  if (now.frf) r.frf = protocol::CurrentFrf{now.frf_source, now.frf->f_hz.size()};
  if (now.drive) r.drive = protocol::CurrentDrive{now.drive_source};
  {
    const std::lock_guard lock(mutex_);
    r.last_job = last_job_;
  }
  if (c.peer != nullptr) {
    r.client = protocol::ClientInfo{c.peer->user, static_cast<std::uint32_t>(c.peer->uid),
                                    may_move(*c.peer, now.rig->daemon)};
  }
  r.data_dir = now.rig->daemon.data_dir;
  r.fs_hz = session_.rig().fs_hz;
  r.channels = config::channel_names(session_.rig());
  for (const auto& ch : session_.rig().channels) {
    r.channel_units.emplace_back(config::channel_unit(ch.dof));
  }
  r.actuators = config::actuator_names(session_.rig());
  return reply_ok(c.id, r);
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::SubscribeRequest&) {
  events_.subscribe(c.conn);
  server_->set_streaming(c.conn, true);
  return reply_ok(c.id, protocol::SubscribeReply{true, protocol::state_name(state())});
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::MonitorRequest& r) {
  if (telemetry_->monitors_of(c.conn) >= Telemetry::kMaxMonitorsPerConnection) {
    return reply_error(
        c.id, {ErrorCode::TooManyStreams,
               "this connection has " + std::to_string(Telemetry::kMaxMonitorsPerConnection) +
                   " monitor streams open already: let one end, or use another "
                   "connection"});
  }
  MonitorSpec m;
  m.connection = c.conn;
  const double fs = session_.rig().fs_hz;
  const double rate = r.rate_hz.value_or(50.0);
  if (rate > fs) {
    return reply_error(c.id, {ErrorCode::BadValue, "rate_hz must be in (0, " +
                                                       std::to_string(static_cast<int>(fs)) + "]"});
  }
  m.duration_s = r.duration_s;
  for (const auto& name : r.signals) {
    const auto found = find_signal(session_.rig(), name);
    if (!found.ref) return reply_error(c.id, {ErrorCode::BadValue, found.error});
    m.names.push_back(name);
    m.signals.push_back(*found.ref);
  }
  if (m.signals.empty()) {
    return reply_error(c.id, {ErrorCode::BadValue, "signals must name at least one signal"});
  }
  m.decimation = static_cast<std::uint64_t>(std::max(1.0, std::round(fs / rate)));
  const protocol::MonitorReply body{m.names, fs / static_cast<double>(m.decimation), m.decimation};
  // The reply goes out before the first sample: both are queued on this connection in order.
  server_->send(c.conn, reply_ok(c.id, body));
  server_->set_streaming(c.conn, true);
  telemetry_->add_monitor(std::move(m));
  return std::string();
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::SetRequest& r) {
  const std::lock_guard lock(mutex_);
  config::RigConfig next = *current_.rig;
  const SettingChange change = apply_setting(next, r.path, r.value);
  if (!change.error.empty()) return reply_error(c.id, {ErrorCode::BadValue, change.error});
  if (change.servo) {
    // A gain changed under a playing drive changes the loop the drive was iterated for and can
    // set it ringing: servo settings change only while the table holds.
    const DaemonState s = state();
    if (s != DaemonState::Idle && s != DaemonState::Armed) {
      return reply_error(
          c.id, {ErrorCode::WrongState, "'" + r.path +
                                            "' is a servo setting: it changes only while the "
                                            "table holds (idle or armed), not while " +
                                            protocol::state_name(s)});
    }
    // A loop that rings, or could with a little more gain, is refused before it is applied
    // (ka 1e6 once shook X at 3.9 g RMS): about 4 ms of eigenvalues on this thread.
    const auto gains = control::servo::ServoGains::from_config(next.servo);
    const auto loop = control::tuning::analyse_loop(next, gains, next.servo.min_gain_margin);
    if (loop.gain_margin() < next.servo.min_gain_margin) {
      std::ostringstream why;
      why << r.path << " = " << r.value
          << (loop.stable() ? " leaves the servo loop a gain margin below servo.min_gain_margin ("
                            : " makes the servo loop unstable (servo.min_gain_margin ")
          << next.servo.min_gain_margin << "): " << loop.describe();
      return reply_error(c.id, {ErrorCode::BadValue, why.str()});
    }
    // Prepared here, off the RT thread; the servo thread takes it between two ticks.
    if (!session_.offer_gains(gains)) {
      return reply_error(c.id, {ErrorCode::QueueFull,
                                "the servo thread has not yet taken the last gains; try again"});
    }
  }
  current_.rig = std::make_shared<const config::RigConfig>(std::move(next));
  spdlog::info("set {} = {} (was {})", r.path, r.value, change.old_value);
  return reply_ok(c.id, protocol::SetReply{r.path, r.value, change.old_value,
                                           change.servo ? "now" : "to the next run"});
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::StopRequest&) {
  const auto job = jobs_.current();
  session_.request_stop();
  // Pressurising has no run to fade: a stop ends it, valves at null and the pressure down.
  if (job == JobKind::HydraulicsOn) session_.cut_supply();
  spdlog::info("stop: {}", job ? std::string("ending ") + job_name(*job) + " with a ramp-down"
                               : std::string("nothing running"));
  return reply_ok(c.id, protocol::StopReply{name_of_job(job)});
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::AbortRequest&) {
  const auto job = jobs_.current();
  session_.request_abort();
  if (job == JobKind::HydraulicsOn) session_.cut_supply();
  spdlog::warn("abort: valves ramp to null{}",
               job ? std::string(", ending ") + job_name(*job) : "");
  if (job) {
    if (job != JobKind::HydraulicsOff) off_after_job_ = true;  // once the job ended
  } else if (session_.hydraulics() != HydraulicsState::Off ||
             session_.status().servo_mode != control::servo::ServoMode::Off) {
    start(jobs_, JobKind::HydraulicsOff, Caller{0, nullptr, c.peer}, [this](const RunTicket&) {
      session_.hydraulics_off();
      return JobResult{HydraulicsOffDone{}};
    });
  }
  return reply_ok(c.id, protocol::AbortReply{name_of_job(job)});
}

}  // namespace shake::daemon
