// The commands that run on the job thread: hydraulics, identify, play, iterate, campaign,
// reset. The socket thread only checks what needs no file and no computation and starts the
// job; the job reads the files (with the peer's rights), checks them against the rig, and
// refuses with nothing moved when they do not fit.
#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <thread>

#include "config/diagnostic.hpp"
#include "config/rig_config.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/iterate/drive_limits.hpp"
#include "control/reference/reference.hpp"
#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/jobs/atomic_file.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/run_files.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/jobs/write_check.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/station/fault_report.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;
using nlohmann::json;
using protocol::ErrorCode;

namespace {

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &tm);
  return buffer;
}

JobResult failed(ErrorCode code, std::string message) {
  return JobFailed{{code, std::move(message)}};
}

}  // namespace

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c,
                                             const protocol::HydraulicsRequest& r) {
  if (r.low) return hydraulics_low(c);
  if (r.on) {
    if (state() == DaemonState::Armed) {
      return reply_line(c.id, HydraulicsOnDone{session_.status().supply_pressure_pa / 1e6, true});
    }
    return start(jobs_, JobKind::HydraulicsOn, c, [this](const RunTicket& ticket) -> JobResult {
      spdlog::info("hydraulics on: low pressure, then high pressure");
      return pressurised("on", session_.hydraulics_on(ticket));
    });
  }
  // Off: at once when a job runs (it is cancelled, and the pressure goes off when it ended;
  // the reply waits for that), else as a job of its own.
  if (const auto job = jobs_.current()) {
    if (*job != JobKind::HydraulicsOff && *job != JobKind::Reset) {
      session_.request_abort();
      if (*job == JobKind::HydraulicsOn) session_.cut_supply();
      off_after_job_ = true;
      spdlog::warn("hydraulics off: ending {}, then valves at null and pressure off",
                   job_name(*job));
    }
    const std::lock_guard lock(mutex_);
    followers_.emplace_back(c.conn, c.id);
    return std::nullopt;
  }
  if (session_.hydraulics() == HydraulicsState::Off &&
      session_.status().servo_mode == control::servo::ServoMode::Off) {
    return reply_line(c.id, HydraulicsOffDone{});
  }
  return start(jobs_, JobKind::HydraulicsOff, c, [this](const RunTicket&) {
    session_.hydraulics_off();
    spdlog::info("hydraulics off: valves at null, pressure off");
    return JobResult{HydraulicsOffDone{}};
  });
}

DaemonCore::Impl::Reply DaemonCore::Impl::hydraulics_low(const Caller& c) {
  const StationStatus st = session_.status();
  if (session_.hydraulics() == HydraulicsState::Low &&
      st.servo_mode == control::servo::ServoMode::Off) {
    return reply_line(c.id, HydraulicsOnDone{st.supply_pressure_pa / 1e6, true, true});
  }
  return start(jobs_, JobKind::HydraulicsOn, c, [this](const RunTicket& ticket) -> JobResult {
    spdlog::info("hydraulics low: low pressure, servo off, valves at null");
    return pressurised("low", session_.hydraulics_low(ticket));
  });
}

JobResult DaemonCore::Impl::pressurised(const char* stage, const HydraulicsOn& r) {
  const bool low = std::string_view(stage) == "low";
  if (r.result == HydraulicsOn::Result::Cancelled) {
    spdlog::warn("hydraulics {}: cancelled; valves at null, pressure off", stage);
    return failed(ErrorCode::RunEnded, std::string("hydraulics ") + stage +
                                           " was cancelled: valves at null, pressure off");
  }
  if (r.result == HydraulicsOn::Result::Failed) {
    spdlog::error("hydraulics {}: {}", stage, r.message);
    return failed(ErrorCode::HydraulicsFailed, r.message);
  }
  const double mpa = session_.status().supply_pressure_pa / 1e6;
  spdlog::info("hydraulics {}: {} pressure reached ({:.1f} MPa), {}", stage, low ? "low" : "high",
               mpa, low ? "servo off" : "servo holding");
  return HydraulicsOnDone{mpa, false, low};
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::IdentifyRequest& r) {
  const FileIdentity who = c.identity();
  const int serial = ++serial_;
  return start(jobs_, JobKind::Identify, c,
               [this, who, serial, save = r.save_frf](const RunTicket& ticket) -> JobResult {
                 const auto rig = current().rig;
                 if (save) {
                   // Before the noise and excitation runs: a save that would fail after them
                   // fails now, with nothing played.
                   const PeerRights as_peer(who);
                   const std::string dir = fs::path(*save).parent_path().string();
                   if (auto why = cannot_write_in(dir)) {
                     return failed(ErrorCode::BadFile,
                                   "save_frf " + *save + ": " + *why + ": nothing was played");
                   }
                 }
                 SessionPlayer player(session_, ticket);
                 IdentifyResult result =
                     identify_rig(*rig, player, [&](const std::string& stage, double f) {
                       publish_progress(JobKind::Identify, stage, f);
                     });
                 if (result.outcome != RunOutcome::Completed) {
                   std::string message =
                       std::string("identification ended: ") + run_outcome_name(result.outcome);
                   if (result.interrupted_samples > 0) {
                     const std::string path =
                         data_path("identify-" + timestamp() + "-" + std::to_string(serial) + "_" +
                                   result.interrupted_stage + "_response_" +
                                   run_outcome_name(result.outcome) + ".csv");
                     const PeerRights daemon_rights(PeerRights::daemon());
                     fs::create_directories(data_dir_);
                     write_signals_csv(path, config::channel_names(*rig), rig->fs_hz,
                                       result.interrupted_response_g);
                     message += "; the " + result.interrupted_stage +
                                " run's samples up to the end are in " + path;
                   }
                   return failed(ErrorCode::RunEnded, message);
                 }
                 if (!result.gate.passed) {
                   return failed(ErrorCode::IdentifyFailed, result.gate.message());
                 }
                 IdentifyDone done{static_cast<std::size_t>(result.frf.f_hz.size()),
                                   result.gate.findings, std::nullopt};
                 if (save) {
                   try {
                     const PeerRights as_peer(who);
                     control::save_frf_csv(*save, result.frf);
                     done.saved = *save;
                   } catch (const std::exception& e) {
                     return failed(ErrorCode::BadFile, *save + ": " + e.what());
                   }
                 }
                 auto frf = std::make_shared<const control::Frf>(std::move(result.frf));
                 save_current_frf(*frf);
                 const std::lock_guard lock(mutex_);
                 current_.frf = frf;
                 current_.frf_source = "identified";
                 return done;
               });
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::PlayRequest&) {
  const Current now = current();
  if (!now.drive) {
    return protocol::reply_error(
        c.id, {ErrorCode::NoDrive, "no drive to play: run iterate or campaign first"});
  }
  const int serial = ++serial_;
  return start(jobs_, JobKind::Play, c, [this, now, serial](const RunTicket& ticket) -> JobResult {
    // The same pre-run check as every iteration's run, against the limits as they are now
    // (`set limits.*` may have tightened them since the drive was made).
    const control::iterate::LimitReport limits =
        control::iterate::DriveLimits(*now.rig).check(*now.drive);
    if (!limits.ok()) {
      return failed(ErrorCode::LimitsExceeded,
                    "the drive " + now.drive_source +
                        " exceeds the rig's limits: " + limits.describe() + "; nothing was played");
    }
    const PlayResult result = session_.play(RunKind::Play, *now.drive, ticket, [&](double f) {
      publish_progress(JobKind::Play, "play", f);
    });
    PlayDone done{result.outcome, result.samples_played, ""};
    if (result.samples_played == 0) return done;
    const bool complete = result.outcome == RunOutcome::Completed;
    done.response =
        data_path("play-" + timestamp() + "-" + std::to_string(serial) + "_response" +
                  (complete ? "" : std::string("_") + run_outcome_name(result.outcome)) + ".csv");
    const PeerRights daemon_rights(PeerRights::daemon());
    fs::create_directories(data_dir_);
    write_signals_csv(done.response, config::channel_names(*now.rig), now.rig->fs_hz,
                      result.response_g.topRows(result.samples_played));
    return done;
  });
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::IterateRequest& r) {
  const Current now = current();
  if (!now.reference) {
    return protocol::reply_error(c.id,
                                 {ErrorCode::NoReference, "no reference: load-reference first"});
  }
  if (!now.frf) {
    return protocol::reply_error(c.id, {ErrorCode::NoFrf, "no FRF: identify or load-frf first"});
  }
  CampaignSpec spec;
  spec.reference = *now.reference;
  spec.reference_source = now.reference_source;
  spec.method = r.method.value_or(now.rig->iteration.method);
  spec.frf_path = data_path("current_frf.csv");
  spec.iterations = r.iterations;
  spec.gain = r.gain;
  spec.learning_gain = r.learning_gain;
  spec.started_by = c.identity().user;
  spec.out_dir = data_path("iterate-" + timestamp() + "-" + std::to_string(++serial_));
  protocol::CampaignRequest as_campaign;
  as_campaign.out = spec.out_dir;
  // data_dir is the daemon's: the iteration writes with the daemon's rights.
  return start(jobs_, JobKind::Iterate, c,
               [this, spec = std::move(spec), as_campaign](const RunTicket& ticket) {
                 return run_campaign(spec, as_campaign, ticket);
               });
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::CampaignRequest& r) {
  if (!fs::path(r.out).is_absolute()) {
    return protocol::reply_error(
        c.id, {ErrorCode::BadValue, "out must be an absolute path, got '" + r.out + "'"});
  }
  if (r.levels) {
    try {
      parse_campaign_levels(*r.levels);
    } catch (const std::invalid_argument& e) {
      return protocol::reply_error(c.id, {ErrorCode::BadValue, e.what()});
    }
  }
  const FileIdentity who = c.identity();
  return start(jobs_, JobKind::Campaign, c,
               [this, who, request = r](const RunTicket& ticket) -> JobResult {
                 CampaignSpec spec;
                 spec.out_dir = request.out;
                 spec.started_by = who.user;
                 // The whole campaign reads and writes as the peer: its files, its folder.
                 const PeerRights as_peer(who);
                 return run_campaign(std::move(spec), request, ticket);
               });
}

JobResult DaemonCore::Impl::run_campaign(CampaignSpec spec,
                                         const protocol::CampaignRequest& request,
                                         const RunTicket& ticket) {
  const bool resume = request.resume;
  const auto now = current();
  const config::RigConfig& rig = *now.rig;
  if (resume) {
    std::error_code ec;
    if (!fs::exists(fs::path(spec.out_dir) / "campaign.json", ec)) {
      return failed(ErrorCode::BadFile,
                    spec.out_dir + ": no campaign to resume (no campaign.json)");
    }
  } else if (request.reference) {
    std::error_code ec;
    if (fs::exists(fs::path(spec.out_dir) / "summary.json", ec) || ec) {
      return failed(ErrorCode::BadFile,
                    spec.out_dir + (ec ? ": " + ec.message()
                                       : std::string(" already holds a campaign (summary.json): "
                                                     "use a new folder, or resume it")));
    }
    try {
      spec.method = request.method.value_or(rig.iteration.method);
      spec.iterations = request.iterations.value_or(0);
      spec.gain = request.gain;
      spec.learning_gain = request.learning_gain;
      if (request.levels) spec.levels = parse_campaign_levels(*request.levels);
      spec.save_frf = request.save_frf;
      LoadedReference loaded = load_rig_reference(rig, *request.reference, request.channel);
      if (!loaded.fits) {
        return failed(
            ErrorCode::BadFile,
            *request.reference + ": the reference does not fit the table:\n" + loaded.fit_report);
      }
      spec.reference = std::move(loaded.reference);
      spec.reference_source = loaded.source;
      spec.reference_conditioning = std::move(loaded.conditioning);
      spec.reference_warnings = std::move(loaded.warnings);
      for (const auto& w : spec.reference_warnings) spdlog::warn("campaign reference: {}", w);
      if (request.frf) {
        load_rig_frf(rig, *request.frf);
        spec.frf_path = fs::absolute(*request.frf).string();
      } else if (!request.identify && now.frf) {
        spec.frf_path = data_path("current_frf.csv");
      }
    } catch (const std::exception& e) {
      return failed(ErrorCode::BadFile, e.what());
    }
    // The folder last, once the files fit, before anything moves, with the rights the job runs
    // with (the peer's).
    fs::create_directories(spec.out_dir, ec);
    if (ec) {
      return failed(ErrorCode::BadFile,
                    spec.out_dir + ": cannot create the campaign folder: " + ec.message());
    }
  }
  const JobKind kind = request.reference || resume ? JobKind::Campaign : JobKind::Iterate;
  const std::string label = resume ? "campaign (resume)" : job_name(kind);
  spdlog::info("{} into {}", label, spec.out_dir);
  SessionPlayer player(session_, ticket);
  Campaign campaign(rig, player, [this, kind](const std::string& event, json body) {
    publish_campaign_event(kind, event, std::move(body));
  });
  CampaignOutcome o;
  try {
    o = resume ? campaign.resume(spec.out_dir) : campaign.run(spec);
  } catch (const CampaignCannotStore& e) {
    return failed(ErrorCode::BadFile, e.what());
  } catch (const config::InputError& e) {
    // A file of the folder (a resume's campaign.json, summary.json, FRF) that does not hold.
    return failed(ErrorCode::BadFile, e.what());
  }
  const auto& iterations = o.summary.iterations;
  spdlog::info("{} {}: {} iteration(s){}", label, campaign_result_name(o.result), iterations.size(),
               o.reason.empty() ? "" : " (" + o.reason + ")");
  CampaignDone done;
  done.result = o.result;
  done.out = o.out_dir;
  done.iterations = iterations.size();
  done.summary = (fs::path(o.out_dir) / "summary.json").string();
  done.reason = o.reason;
  for (const LevelSummary& l : o.summary.levels) {
    CampaignLevelDone level{.level = l.level, .table_runs = l.table_runs, .worst_rmse_rel = {}};
    if (!l.worst_rmse_rel.empty()) level.worst_rmse_rel = l.worst_rmse_rel.back();
    done.levels.push_back(level);
  }
  if (kind == JobKind::Campaign && o.reference.g.size() > 0) {
    // The campaign's reference stays loaded: `iterate` and `play` go on from it (before:
    // status said "reference": null and iterate no_reference).
    const std::lock_guard lock(mutex_);
    current_.reference = std::make_shared<const control::Reference>(o.reference);
    current_.reference_source = o.reference_source;
  }
  if (!iterations.empty()) {
    done.worst_rmse_rel = iterations.back().worst_rmse_rel();
    // The last control drive becomes the current one, and the campaign's FRF with it.
    const std::string drive_path =
        (fs::path(o.out_dir) / run_file_name("iter_" + std::to_string(iterations.back().k)))
            .string();
    auto drive = std::make_shared<const Eigen::MatrixXd>(read_run_signal(
        drive_path, "drive", config::channel_names(session_.rig()), session_.rig().fs_hz));
    auto frf = std::make_shared<const control::Frf>(
        control::load_frf_csv((fs::path(o.out_dir) / "frf.csv").string()));
    save_current_frf(*frf);
    const std::lock_guard lock(mutex_);
    current_.drive = drive;
    current_.drive_source = drive_path;
    current_.frf = frf;
    current_.frf_source = (fs::path(o.out_dir) / "frf.csv").string();
  }
  return done;
}

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::ResetRequest& r) {
  // With the pressure off a stuck spool gives no flow: the monitor cannot see it, so "the
  // cause is gone" would be a guess, and the next `hydraulics on` would move the table on it.
  // The operator says the valve was checked (or replaced); the low stage then checks it again.
  const StationStatus latched = session_.status();
  if (latched.fault == FaultCode::ValveStuck && !r.valve_checked) {
    const std::string why =
        "refused: " + describe_fault(latched.fault_record, session_.rig()) +
        "; a stuck valve cannot be seen with the pressure off: check or replace the valve, then "
        "reset with valve_checked (shakectl reset --valve-checked)";
    spdlog::error("reset: {}", why);
    return protocol::reply_error(c.id, {ErrorCode::ResetFailed, why});
  }
  return start(jobs_, JobKind::Reset, c, [this](const RunTicket&) -> JobResult {
    const StationStatus before = session_.status();
    if (auto still = session_.reset()) {
      spdlog::error("reset: {}", *still);
      return failed(ErrorCode::ResetFailed, *still + " (valves at null, pressure off)");
    }
    // The servo thread checks the sensors every tick: a fault whose cause is still there
    // latches again at once.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const StationStatus after = session_.status();
    if (after.fault != FaultCode::None) {
      const std::string why =
          std::string(after.fault_record.cause_present ? "refused while the cause is present: "
                                                       : "the fault persists: ") +
          describe_fault(after.fault_record, session_.rig());
      spdlog::error("reset: {}", why);
      return failed(ErrorCode::ResetFailed, why + " (valves at null, pressure off)");
    }
    spdlog::info("reset: {} cleared, valves at null, pressure off", fault_name(before.fault));
    return ResetDone{before.fault};
  });
}

}  // namespace shake::daemon
