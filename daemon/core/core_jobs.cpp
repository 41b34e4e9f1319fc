// The commands that run on the job thread: hydraulics, identify, play, iterate, campaign,
// reset. Each checks its request and its files here, on the socket thread, and refuses with
// nothing changed; only then does the job start.
#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <thread>

#include "config/diagnostic.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/iterate/drive_limits.hpp"
#include "daemon/core/daemon_core.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/jobs/atomic_file.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;

namespace {

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &tm);
  return buffer;
}

config::IterationMethod method_of(const json& args, const config::RigConfig& rig) {
  if (!args.contains("method") || args["method"].is_null()) return rig.iteration.method;
  return args["method"] == "traditional" ? config::IterationMethod::Traditional
                                         : config::IterationMethod::Adaptive;
}

std::optional<double> number_of(const json& args, const char* key) {
  if (!args.contains(key) || args[key].is_null()) return std::nullopt;
  return args[key].get<double>();
}

bool flag_of(const json& args, const char* key) {
  return args.contains(key) && args[key].is_boolean() && args[key].get<bool>();
}

std::optional<std::string> string_of(const json& args, const char* key) {
  if (!args.contains(key) || args[key].is_null()) return std::nullopt;
  return args[key].get<std::string>();
}

/// A refusal of a gain outside what the iteration accepts, or nothing.
std::optional<std::string> check_gains(const std::optional<double>& gain,
                                       const std::optional<double>& learning_gain) {
  if (gain && !(*gain > 0.0 && *gain <= 2.0)) return "gain must be in (0, 2]";
  if (learning_gain && !(*learning_gain > 0.0 && *learning_gain <= 2.0)) {
    return "learning_gain must be in (0, 2]";
  }
  return std::nullopt;
}

}  // namespace

DaemonCore::Reply DaemonCore::start_job(ConnectionId conn, const json& id, const std::string& name,
                                        Job job) {
  if (shutting_down_) return reply_error(id, "shutting_down", "the daemon is shutting down");
  if (const auto running = jobs_.current()) {
    return reply_error(id, "busy", "'" + name + "' refused: the job '" + *running + "' is running");
  }
  cancel_ = RunOutcome::Pending;
  const bool started = jobs_.try_start(name, [this, conn, id, name, job = std::move(job)] {
    std::string line;
    try {
      line = job();
    } catch (const std::exception& e) {
      spdlog::error("{}: {}", name, e.what());
      line = reply_error(id, "job_failed", e.what());
    }
    if (off_after_job_.exchange(false)) session_.hydraulics_off();
    json reply = json::parse(line, nullptr, false);
    reply.erase("id");
    {
      const std::lock_guard lock(mutex_);
      last_job_ = {{"job", name}, {"reply", reply}};
    }
    // Once the job no longer counts as running: subscribers see the state it left before its
    // end event, and the client may start the next job as soon as it has the reply.
    return JobThread::Then([this, conn, name, line, reply] {
      poll();
      events_.publish("job", {{"job", name}, {"reply", reply}});
      server_->send_reply(conn, line);
    });
  });
  if (!started) return reply_error(id, "busy", "'" + name + "' refused: a job is running");
  poll();
  return std::nullopt;
}

void DaemonCore::publish_job_event(const std::string& job, const std::string& kind, json body) {
  if (kind == "iteration") {
    double worst = 0;
    for (const auto& v : body["rmse_rel"]) worst = std::max(worst, v.get<double>());
    spdlog::info("{}: iteration {} done, {} table runs, worst relative RMSE {:.1f} %", job,
                 body["k"].get<int>(), body["table_runs"].get<int>(), 100 * worst);
  } else if (kind == "run") {
    spdlog::info("{}: {} run {}", job, body["kind"].get<std::string>(), body["k"].get<int>());
  }
  body["job"] = job;
  events_.publish(kind, std::move(body));
}

DaemonCore::Reply DaemonCore::hydraulics(ConnectionId conn, const Request& r) {
  const json id = r.id;
  if (r.args["state"] == "on") {
    if (state() == DaemonState::Armed) {
      return reply_ok(id, {{"hydraulics", "high"}, {"already", true}});
    }
    return start_job(conn, id, "hydraulics", [this, id] {
      spdlog::info("hydraulics on: low pressure, then high pressure");
      if (auto error = session_.hydraulics_on()) {
        spdlog::error("hydraulics on: {}", *error);
        return reply_error(id, "hydraulics_failed", *error);
      }
      const double mpa = session_.status().supply_pressure_pa / 1e6;
      spdlog::info("hydraulics on: high pressure reached ({:.1f} MPa), servo holding", mpa);
      return reply_ok(id, {{"hydraulics", "high"}, {"supply_pressure_mpa", mpa}});
    });
  }
  return start_job(conn, id, "hydraulics", [this, id] {
    session_.hydraulics_off();
    spdlog::info("hydraulics off: valves at null, pressure off");
    return reply_ok(id, {{"hydraulics", "off"}});
  });
}

DaemonCore::Reply DaemonCore::identify(ConnectionId conn, const Request& r) {
  const json id = r.id;
  const auto save = string_of(r.args, "save_frf");
  return start_job(conn, id, "identify", [this, id, save] {
    config::RigConfig rig;
    {
      const std::lock_guard lock(mutex_);
      rig = rig_;
    }
    IdentifyResult result = identify_rig(rig, player_, [&](const std::string& stage, double f) {
      publish_job_event("identify", "progress", {{"stage", stage}, {"fraction", f}});
    });
    if (result.outcome != RunOutcome::Completed) {
      return reply_error(id, "run_ended",
                         std::string("identification ended: ") + run_outcome_name(result.outcome));
    }
    if (!result.gate.passed) return reply_error(id, "identify_failed", result.gate.message());
    if (save) control::save_frf_csv(*save, result.frf);
    json body = {{"lines", result.frf.f_hz.size()}, {"warnings", result.gate.findings}};
    if (save) body["saved"] = *save;
    const std::lock_guard lock(mutex_);
    frf_ = std::move(result.frf);
    frf_source_ = "identified";
    save_current_frf();
    return reply_ok(id, body);
  });
}

DaemonCore::Reply DaemonCore::play(ConnectionId conn, const Request& r) {
  const json id = r.id;
  Eigen::MatrixXd drive;
  {
    const std::lock_guard lock(mutex_);
    if (!drive_) {
      return reply_error(id, "no_drive", "no drive to play: run iterate or campaign first");
    }
    drive = *drive_;
    // The same pre-run check as every iteration's run, against the limits as they are now
    // (`set limits.*` may have tightened them since the drive was made).
    const control::iterate::LimitReport limits = control::iterate::DriveLimits(rig_).check(drive);
    if (!limits.ok()) {
      return reply_error(id, "limits_exceeded",
                         "the drive " + drive_source_ + " exceeds the rig's limits: " +
                             limits.describe() + "; nothing was played");
    }
  }
  const int serial = ++job_serial_;
  return start_job(conn, id, "play", [this, id, drive, serial] {
    const PlayResult result = player_.play(RunKind::Play, drive, [&](double f) {
      publish_job_event("play", "progress", {{"stage", "play"}, {"fraction", f}});
    });
    if (result.outcome != RunOutcome::Completed) {
      return reply_error(id, "run_ended",
                         std::string("the run ended: ") + run_outcome_name(result.outcome));
    }
    fs::create_directories(data_dir_);
    const std::string path = (fs::path(data_dir_) / ("play-" + timestamp() + "-" +
                                                     std::to_string(serial) + "_response.csv"))
                                 .string();
    write_signals_csv(path, channel_names(session_.rig()), session_.rig().fs_hz, result.response_g);
    return reply_ok(
        id, {{"outcome", "completed"}, {"samples", result.samples_played}, {"response", path}});
  });
}

DaemonCore::Reply DaemonCore::iterate(ConnectionId conn, const Request& r) {
  CampaignSpec spec;
  {
    const std::lock_guard lock(mutex_);
    if (!reference_) return reply_error(r.id, "no_reference", "no reference: load-reference first");
    if (!frf_) return reply_error(r.id, "no_frf", "no FRF: identify or load-frf first");
    spec.reference = *reference_;
    spec.reference_source = reference_source_;
    spec.method = method_of(r.args, rig_);
  }
  spec.frf_path = (fs::path(data_dir_) / "current_frf.csv").string();
  spec.iterations = r.args["iterations"].get<int>();
  spec.gain = number_of(r.args, "gain");
  spec.learning_gain = number_of(r.args, "learning_gain");
  if (spec.iterations < 0 || spec.iterations > 1000) {
    return reply_error(r.id, "bad_value", "iterations must be in [0, 1000]");
  }
  if (auto why = check_gains(spec.gain, spec.learning_gain)) {
    return reply_error(r.id, "bad_value", *why);
  }
  spec.out_dir =
      (fs::path(data_dir_) / ("iterate-" + timestamp() + "-" + std::to_string(++job_serial_)))
          .string();
  return start_job(conn, r.id, "iterate", campaign_job(r.id, std::move(spec), false));
}

DaemonCore::Reply DaemonCore::campaign(ConnectionId conn, const Request& r) {
  const std::string out = r.args["out"].get<std::string>();
  const bool resume = flag_of(r.args, "resume");
  if (!fs::path(out).is_absolute()) {
    return reply_error(r.id, "bad_value", "out must be an absolute path, got '" + out + "'");
  }
  CampaignSpec spec;
  spec.out_dir = out;
  if (resume) {
    for (const char* key : {"reference", "channel", "frf", "identify", "save_frf", "method",
                            "iterations", "gain", "learning_gain"}) {
      if (r.args.contains(key) && !r.args[key].is_null()) {
        return reply_error(r.id, "bad_field",
                           std::string("'") + key +
                               "' is not allowed with resume: the campaign "
                               "continues as it was asked for (campaign.json)");
      }
    }
    if (!fs::exists(fs::path(out) / "campaign.json")) {
      return reply_error(r.id, "bad_file", out + ": no campaign to resume (no campaign.json)");
    }
    return start_job(conn, r.id, "campaign", campaign_job(r.id, std::move(spec), true));
  }
  const auto reference = string_of(r.args, "reference");
  if (!reference)
    return reply_error(r.id, "missing_field", "'campaign' needs 'reference' (or resume)");
  if (!r.args.contains("iterations") || r.args["iterations"].is_null()) {
    return reply_error(r.id, "missing_field", "'campaign' needs 'iterations' (or resume)");
  }
  spec.iterations = r.args["iterations"].get<int>();
  if (spec.iterations < 0 || spec.iterations > 1000) {
    return reply_error(r.id, "bad_value", "iterations must be in [0, 1000]");
  }
  spec.gain = number_of(r.args, "gain");
  spec.learning_gain = number_of(r.args, "learning_gain");
  if (auto why = check_gains(spec.gain, spec.learning_gain)) {
    return reply_error(r.id, "bad_value", *why);
  }
  const auto frf = string_of(r.args, "frf");
  const bool identify = flag_of(r.args, "identify");
  if (frf && identify) return reply_error(r.id, "bad_field", "give 'frf' or 'identify', not both");
  spec.save_frf = string_of(r.args, "save_frf");
  if (spec.save_frf && frf) {
    return reply_error(r.id, "bad_field", "'save_frf' saves an identified FRF: not with 'frf'");
  }
  if (fs::exists(fs::path(out) / "summary.json")) {
    return reply_error(r.id, "bad_file",
                       out +
                           " already holds a campaign (summary.json): use a new folder, or "
                           "resume it");
  }
  try {
    const std::lock_guard lock(mutex_);
    spec.method = method_of(r.args, rig_);
    LoadedReference loaded = load_rig_reference(rig_, *reference, string_of(r.args, "channel"));
    if (!loaded.fits) {
      return reply_error(
          r.id, "bad_file",
          *reference + ": the reference does not fit the table:\n" + loaded.fit_report);
    }
    spec.reference = std::move(loaded.reference);
    spec.reference_source = loaded.source;
    if (frf) {
      load_rig_frf(rig_, *frf);
      spec.frf_path = fs::absolute(*frf).string();
    } else if (!identify && frf_) {
      spec.frf_path = (fs::path(data_dir_) / "current_frf.csv").string();
    }
  } catch (const std::exception& e) {
    return reply_error(r.id, "bad_file", e.what());
  }
  return start_job(conn, r.id, "campaign", campaign_job(r.id, std::move(spec), false));
}

DaemonCore::Job DaemonCore::campaign_job(const json& id, CampaignSpec spec, bool resume) {
  return [this, id, spec = std::move(spec), resume] {
    config::RigConfig rig;
    {
      const std::lock_guard lock(mutex_);
      rig = rig_;
    }
    const std::string job = resume ? "campaign (resume)" : "campaign";
    spdlog::info("{} into {}", job, spec.out_dir);
    Campaign campaign(rig, player_, [this](const std::string& kind, json body) {
      publish_job_event("campaign", kind, std::move(body));
    });
    const CampaignOutcome o = resume ? campaign.resume(spec.out_dir) : campaign.run(spec);
    const auto& iterations = o.summary["iterations"];
    spdlog::info("{} {}: {} iteration(s){}", job, o.result, iterations.size(),
                 o.reason.empty() ? "" : " (" + o.reason + ")");
    json body = {{"result", o.result},
                 {"out", o.out_dir},
                 {"iterations", iterations.size()},
                 {"summary", (fs::path(o.out_dir) / "summary.json").string()}};
    if (!o.reason.empty()) body["reason"] = o.reason;
    if (!iterations.empty()) {
      const int k = iterations.back()["k"].get<int>();
      const std::string drive =
          (fs::path(o.out_dir) / ("iter_" + std::to_string(k) + "_drive.csv")).string();
      Eigen::MatrixXd d = load_drive_csv(drive);
      control::Frf frf = control::load_frf_csv((fs::path(o.out_dir) / "frf.csv").string());
      const std::lock_guard lock(mutex_);
      drive_ = std::move(d);
      drive_source_ = drive;
      frf_ = std::move(frf);
      frf_source_ = (fs::path(o.out_dir) / "frf.csv").string();
      save_current_frf();
      body["worst_rmse_rel"] = 0.0;
      for (const auto& v : iterations.back()["rmse_rel"]) {
        body["worst_rmse_rel"] = std::max(body["worst_rmse_rel"].get<double>(), v.get<double>());
      }
    }
    if (o.result == "completed" || o.result == "converged") return reply_ok(id, body);
    json reply = body;
    reply["id"] = id;
    reply["ok"] = false;
    reply["error"] = {{"code", "campaign_" + o.result},
                      {"message", o.reason.empty() ? o.result : o.reason}};
    return reply.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  };
}

DaemonCore::Reply DaemonCore::reset(ConnectionId conn, const Request& r) {
  const json id = r.id;
  return start_job(conn, id, "reset", [this, id] {
    const StationStatus before = session_.status();
    session_.reset();
    // The servo thread checks the sensors every tick: a fault whose cause is still there
    // latches again at once.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const StationStatus after = session_.status();
    if (after.fault != FaultCode::None) {
      const std::string why =
          std::string("the fault persists: ") + fault_name(after.fault) +
          (after.fault_actuator >= 0 ? " at actuator " + std::to_string(after.fault_actuator) : "");
      spdlog::error("reset: {}", why);
      return reply_error(id, "reset_failed", why + " (valves at null, pressure off)");
    }
    spdlog::info("reset: {} cleared, valves at null, pressure off", fault_name(before.fault));
    return reply_ok(id, {{"state", state_name(state())}, {"cleared", fault_name(before.fault)}});
  });
}

}  // namespace shake::daemon
