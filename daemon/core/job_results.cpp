#include "daemon/core/job_results.hpp"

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

struct BodyOf {
  json operator()(const JobFailed&) const { return json::object(); }
  json operator()(const HydraulicsOnDone& h) const {
    json j = {{"hydraulics", h.low ? "low" : "high"}, {"supply_pressure_mpa", h.supply_pressure_mpa}};
    if (h.already) j["already"] = true;
    return j;
  }
  json operator()(const HydraulicsOffDone& h) const {
    json j = {{"hydraulics", "off"}};
    if (h.cancelled) j["cancelled"] = *h.cancelled;
    return j;
  }
  json operator()(const IdentifyDone& i) const {
    json j = {{"lines", i.lines}, {"warnings", i.warnings}};
    if (i.saved) j["saved"] = *i.saved;
    return j;
  }
  json operator()(const PlayDone& p) const {
    json j = {{"outcome", run_outcome_name(p.outcome)}, {"samples", p.samples}};
    if (!p.response.empty()) j["response"] = p.response;
    return j;
  }
  json operator()(const CampaignDone& c) const {
    json j = {{"result", campaign_result_name(c.result)},
              {"out", c.out},
              {"iterations", c.iterations},
              {"summary", c.summary}};
    if (!c.reason.empty()) j["reason"] = c.reason;
    if (c.worst_rmse_rel) j["worst_rmse_rel"] = *c.worst_rmse_rel;
    if (!c.levels.empty()) {
      json levels = json::array();
      for (const CampaignLevelDone& l : c.levels) {
        json e = {{"level", l.level}, {"table_runs", l.table_runs}};
        if (l.worst_rmse_rel) e["worst_rmse_rel"] = *l.worst_rmse_rel;
        levels.push_back(std::move(e));
      }
      j["levels"] = std::move(levels);
    }
    return j;
  }
  json operator()(const ResetDone& r) const {
    return {{"state", "idle"}, {"cleared", fault_name(r.cleared)}};
  }
  json operator()(const ReferenceLoaded& r) const {
    return {{"source", r.source},         {"channels", r.channels},
            {"samples", r.samples},       {"fs_hz", r.fs_hz},
            {"duration_s", r.duration_s}, {"conditioned", r.conditioned_here ? "here" : "already"}};
  }
  json operator()(const FrfLoaded& f) const {
    return {{"path", f.path}, {"lines", f.lines}, {"outputs", f.outputs}};
  }
  json operator()(const FrfSaved& f) const { return {{"path", f.path}}; }
  json operator()(const ValveDone& v) const {
    const OpenLoopVerdict& verdict = v.verdict;
    json j = {{"actuator", v.actuator},
              {"offset", v.record.offset},
              {"seconds", v.seconds},
              {"outcome", open_loop_outcome_name(v.outcome())}};
    if (v.record.outcome == OpenLoopRecord::Outcome::Refused) return j;
    j["displacement_change_mm"] = verdict.displacement_change_m * 1e3;
    j["velocity_mm_s"] = verdict.velocity_mps * 1e3;
    j["pressure_change_mpa"] = verdict.pressure_change_pa / 1e6;
    if (v.reverse) {
      j["drift_mm"] = verdict.drift_m * 1e3;
      j["drift_mpa"] = verdict.drift_pa / 1e6;
    }
    j["max_internal_pressure_mpa"] =
        std::max(v.record.max_internal_pressure_pa,
                 v.reverse ? v.reverse->max_internal_pressure_pa : 0.0) / 1e6;
    j["moved"] = verdict.moved;
    j["ended"] = open_loop_ended_name(v.record.ended != OpenLoopRecord::Ended::Time || !v.reverse
                                          ? v.record.ended
                                          : v.reverse->ended);
    if (!verdict.polarity.empty()) {
      j["polarity"] = verdict.polarity;
      j["evidence"] = verdict.evidence;
    }
    return j;
  }
};

}  // namespace

std::optional<Error> error_of(const JobResult& r) { return std::visit(ErrorOf{}, r); }

json reply_body(const JobResult& r) { return std::visit(BodyOf{}, r); }

std::string reply_line(const json& id, const JobResult& r) {
  if (auto e = error_of(r)) return protocol::reply_error(id, *e, reply_body(r));
  return protocol::reply_ok(id, reply_body(r));
}

json reply_summary(const JobResult& r) {
  json j = reply_body(r);
  const auto e = error_of(r);
  j["ok"] = !e.has_value();
  if (e) j["error"] = {{"code", protocol::error_code_name(e->code)}, {"message", e->message}};
  return j;
}

}  // namespace shake::daemon
