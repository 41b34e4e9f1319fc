#include "daemon/core/job_results.hpp"

#include <algorithm>

#include "daemon/protocol/replies.hpp"

namespace shake::daemon {

using nlohmann::json;
using protocol::Error;
using protocol::ErrorCode;

namespace {

struct ErrorOf {
  std::optional<Error> operator()(const JobFailed& f) const { return f.error; }
  std::optional<Error> operator()(const PlayDone& p) const {
    if (p.outcome == RunOutcome::Completed) return std::nullopt;
    std::string message = std::string("the run ended: ") + run_outcome_name(p.outcome);
    if (!p.response.empty()) message += "; its samples up to the end are in " + p.response;
    return Error{ErrorCode::RunEnded, message};
  }
  std::optional<Error> operator()(const CampaignDone& c) const {
    if (campaign_succeeded(c.result)) return std::nullopt;
    const ErrorCode code = c.result == CampaignResult::Diverged ? ErrorCode::CampaignDiverged
                           : c.result == CampaignResult::Fault  ? ErrorCode::CampaignFault
                           : c.result == CampaignResult::Failed ? ErrorCode::JobFailed
                                                                : ErrorCode::CampaignAborted;
    return Error{code, c.reason.empty() ? campaign_result_name(c.result) : c.reason};
  }
  std::optional<Error> operator()(const ValveDone& v) const {
    using O = OpenLoopRecord::Outcome;
    const O outcome = v.outcome();
    switch (outcome) {
      case O::Completed:
        return std::nullopt;
      case O::Refused:
        return Error{ErrorCode::WrongState,
                     "the servo thread refused it (a fault latched, or the servo neither off nor "
                     "holding): nothing moved"};
      case O::Pending:
        return Error{ErrorCode::RunEnded,
                     "the servo thread did not end the offset in time: aborted (valves ramp to "
                     "null)"};
      default:
        return Error{ErrorCode::RunEnded,
                     std::string("the valve offset ended: ") + open_loop_outcome_name(outcome)};
    }
  }
  template <class T>
  std::optional<Error> operator()(const T&) const {
    return std::nullopt;
  }
};

/// Each result as the reply its command has (hydraulics on and off share one).
struct ToReply {
  ReplyBody operator()(const JobFailed&) const { return protocol::NoFields{}; }
  ReplyBody operator()(const HydraulicsOnDone& h) const {
    protocol::HydraulicsReply r{.hydraulics = h.low ? "low" : "high",
                                .supply_pressure_mpa = h.supply_pressure_mpa};
    if (h.already) r.already = true;
    return r;
  }
  ReplyBody operator()(const HydraulicsOffDone& h) const {
    return protocol::HydraulicsReply{.hydraulics = "off", .cancelled = h.cancelled};
  }
  ReplyBody operator()(const IdentifyDone& i) const {
    return protocol::IdentifyReply{.lines = i.lines, .warnings = i.warnings, .saved = i.saved};
  }
  ReplyBody operator()(const PlayDone& p) const {
    protocol::PlayReply r{.outcome = run_outcome_name(p.outcome), .samples = p.samples};
    if (!p.response.empty()) r.response = p.response;
    return r;
  }
  ReplyBody operator()(const CampaignDone& c) const {
    protocol::CampaignReply r{.result = campaign_result_name(c.result),
                              .out = c.out,
                              .iterations = c.iterations,
                              .summary = c.summary,
                              .worst_rmse_rel = c.worst_rmse_rel};
    if (!c.reason.empty()) r.reason = c.reason;
    if (!c.levels.empty()) {
      r.levels.emplace();
      for (const CampaignLevelDone& l : c.levels) {
        r.levels->push_back({l.level, l.table_runs, l.worst_rmse_rel});
      }
    }
    return r;
  }
  ReplyBody operator()(const ResetDone& r) const {
    return protocol::ResetReply{.state = "idle", .cleared = fault_name(r.cleared)};
  }
  ReplyBody operator()(const ReferenceLoaded& r) const {
    return protocol::LoadReferenceReply{.source = r.source,
                                        .channels = r.channels,
                                        .samples = r.samples,
                                        .fs_hz = r.fs_hz,
                                        .duration_s = r.duration_s,
                                        .conditioned = r.conditioned_here ? "here" : "already"};
  }
  ReplyBody operator()(const FrfLoaded& f) const {
    return protocol::LoadFrfReply{.path = f.path, .lines = f.lines, .outputs = f.outputs};
  }
  ReplyBody operator()(const FrfSaved& f) const { return protocol::SaveFrfReply{f.path}; }
  ReplyBody operator()(const ValveDone& v) const {
    const OpenLoopVerdict& verdict = v.verdict;
    protocol::ValveReply r{.actuator = v.actuator,
                           .offset = v.record.offset,
                           .seconds = v.seconds,
                           .outcome = open_loop_outcome_name(v.outcome())};
    if (v.record.outcome == OpenLoopRecord::Outcome::Refused) return r;  // nothing measured
    r.displacement_change_mm = verdict.displacement_change_m * 1e3;
    r.velocity_mm_s = verdict.velocity_mps * 1e3;
    r.pressure_change_mpa = verdict.pressure_change_pa / 1e6;
    if (v.reverse) {
      r.drift_mm = verdict.drift_m * 1e3;
      r.drift_mpa = verdict.drift_pa / 1e6;
    }
    r.max_internal_pressure_mpa = std::max(v.record.max_internal_pressure_pa,
                                           v.reverse ? v.reverse->max_internal_pressure_pa : 0.0) /
                                  1e6;
    r.moved = verdict.moved;
    r.ended = open_loop_ended_name(v.record.ended != OpenLoopRecord::Ended::Time || !v.reverse
                                       ? v.record.ended
                                       : v.reverse->ended);
    if (!verdict.polarity.empty()) {
      r.polarity = verdict.polarity;
      r.evidence = verdict.evidence;
    }
    return r;
  }
};

}  // namespace

std::optional<Error> error_of(const JobResult& r) {
  return std::visit(ErrorOf{}, r);
}

ReplyBody reply_of(const JobResult& r) {
  return std::visit(ToReply{}, r);
}

json reply_body(const JobResult& r) {
  return std::visit([](const auto& body) { return json(body); }, reply_of(r));
}

std::string reply_line(const json& id, const JobResult& r) {
  const auto e = error_of(r);
  return std::visit(
      [&](const auto& body) {
        return e ? protocol::reply_error(id, *e, body) : protocol::reply_ok(id, body);
      },
      reply_of(r));
}

json reply_summary(const JobResult& r) {
  json j = reply_body(r);
  const auto e = error_of(r);
  j["ok"] = !e.has_value();
  if (e) j["error"] = protocol::error_detail(*e);
  return j;
}

}  // namespace shake::daemon
